// Limits: a level too large for memory (grid, tessellation, lights, objects, file size,
// nesting, out-of-range numbers) is refused where it enters, with a message naming the file
// and the field; `mrt validate` says the same. A 64 x 64 maze loads and relights by MRT at
// the default resolution.
#include "TestLevels.h"

#include "mrt/level/AutoTile.h"
#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/runtime/Relighter.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

Json emptyLevel() {
    return {{"format", "mrt-level"}, {"version", 1}, {"cells", Json::array()}};
}

Json cellJson(int x, int z, const char* module = "cross") {
    return {{"x", x}, {"z", z}, {"module", module}};
}

/// Parse `j` and expect a refusal naming the source and `field`, containing `text`.
void expectRefused(const Json& j, const std::string& field, const std::string& text) {
    const Result<Level> r = parseLevel(j.dump(), "big.json");
    ASSERT_FALSE(r.ok()) << "accepted; expected a refusal at " << field;
    EXPECT_TRUE(r.error().starts_with("big.json: " + field + ": ")) << r.error();
    EXPECT_NE(r.error().find(text), std::string::npos) << r.error();
    EXPECT_EQ(r.error().find('\n'), std::string::npos) << r.error();
}

std::string tempPath(const std::string& name) {
    return (fs::temp_directory_path() /
            ("mrt-limits-" + std::to_string(getpid()) + "-" + name))
        .string();
}

struct CliRun {
    int exitCode = -1;
    std::string err;
};

CliRun runMrt(const std::string& args) {
    const std::string errPath = tempPath("stderr.txt");
    const std::string cmd = std::string(MRT_BIN_DIR) + "/mrt " + args + " >/dev/null 2>" + errPath;
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream f(errPath);
    std::stringstream ss;
    ss << f.rdbuf();
    r.err = ss.str();
    fs::remove(errPath);
    return r;
}

/// A perfect maze on a w x d grid (depth-first carving, fixed seed), auto-tiled: every cell
/// reachable, every open side facing an open side.
Level perfectMaze(int w, int d, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<std::array<bool, 4>> open(static_cast<std::size_t>(w) * d, {false, false, false, false});
    std::vector<bool> seen(open.size(), false);
    std::vector<int> stack{0};
    seen[0] = true;
    while (!stack.empty()) {
        const int c = stack.back();
        const int x = c % w, z = c / w;
        std::vector<int> options;
        for (int s = 0; s < 4; ++s) {
            const auto [dx, dz] = sideStep(static_cast<Side>(s));
            const int nx = x + dx, nz = z + dz;
            if (nx >= 0 && nx < w && nz >= 0 && nz < d && !seen[nz * w + nx])
                options.push_back(s);
        }
        if (options.empty()) {
            stack.pop_back();
            continue;
        }
        const int s = options[std::uniform_int_distribution<int>(0, static_cast<int>(options.size()) - 1)(rng)];
        const auto [dx, dz] = sideStep(static_cast<Side>(s));
        const int n = (z + dz) * w + (x + dx);
        open[c][s] = true;
        open[n][static_cast<int>(oppositeSide(static_cast<Side>(s)))] = true;
        seen[n] = true;
        stack.push_back(n);
    }
    Level level;
    level.name = "perfect maze";
    for (int z = 0; z < d; ++z)
        for (int x = 0; x < w; ++x) {
            SideSet sides;
            for (int s = 0; s < 4; ++s)
                if (open[z * w + x][s])
                    sides.add(static_cast<Side>(s));
            const TileChoice t = autoTile(sides);
            level.cells.push_back(test::cell(x, z, t.module, t.rotation));
        }
    // One light every 16 x 16 cells (direct light traces every vertex to every light), at a
    // height of 2.5 m off-centre.
    for (int z = 5; z < d; z += 16)
        for (int x = 5; x < w; x += 16)
            level.lights.push_back(test::pointLight(
                {x * level.cellSize + 1.3, 2.5, z * level.cellSize + 2.2}, {20, 18, 15}));
    return level;
}

} // namespace

TEST(StabilityLimits, GridWiderOrDeeperThanTheLimitIsRefusedAtTheCellThatWidensIt) {
    Json j = emptyLevel();
    j["settings"] = {{"resolution", 1}};
    j["cells"].push_back(cellJson(0, 0));
    j["cells"].push_back(cellJson(kMaxGridSide - 1, 0));
    EXPECT_TRUE(parseLevel(j.dump(), "big.json").ok()); // exactly the limit
    j["cells"].push_back(cellJson(kMaxGridSide, 5));
    expectRefused(j, "cells[2]", "at most 256 along x and along z");
    Json deep = emptyLevel();
    deep["cells"].push_back(cellJson(3, -100000));
    deep["cells"].push_back(cellJson(3, 100000));
    expectRefused(deep, "cells[1]", "200001 cells");
}

TEST(StabilityLimits, TooManyVerticesForTheResolutionAreRefused) {
    // 200 x 200 dead ends: 40 000 cells. At resolution 1 they fit (800 000 vertices); at the
    // default resolution 8 they would be 16 million.
    Json j = emptyLevel();
    for (int z = 0; z < 200; ++z)
        for (int x = 0; x < 200; ++x)
            j["cells"].push_back(cellJson(x, z, "dead_end"));
    j["settings"] = {{"resolution", 1}};
    const Result<Level> ok = parseLevel(j.dump(), "big.json");
    ASSERT_TRUE(ok.ok()) << ok.error();
    EXPECT_EQ(levelVertexCount(*ok, 1), 40000 * 5 * 4);
    j["settings"] = {{"resolution", 8}};
    expectRefused(j, "settings.resolution", "16200000 lighting vertices; at most 4194304");
    j.erase("settings");
    expectRefused(j, "cells (at the default resolution)", "lighting vertices");
    j["settings"] = {{"resolution", 65}};
    expectRefused(j, "settings.resolution", "expected an integer in [1, 64]");
    j["settings"] = {{"resolution", "high"}};
    expectRefused(j, "settings.resolution", "expected an integer");
    // The same check for a resolution that comes from elsewhere (a CLI flag).
    const Status s = checkLevelResolution(*ok, 12, "big.json", "--resolution");
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(s.error().starts_with("big.json: --resolution: 40000 cells at resolution 12"))
        << s.error();
}

TEST(StabilityLimits, TooManyLightsOrObjectsAreRefused) {
    Json j = emptyLevel();
    j["cells"].push_back(cellJson(0, 0));
    const Json light = {{"type", "point"}, {"position", {2, 2, 2}}, {"intensity", {1, 1, 1}}};
    j["lights"] = Json::array();
    for (int i = 0; i < kMaxLights; ++i)
        j["lights"].push_back(light);
    EXPECT_TRUE(parseLevel(j.dump(), "big.json").ok());
    j["lights"].push_back(light);
    expectRefused(j, "lights", "1025 lights; at most 1024");
    j["lights"] = Json::array();
    const Json object = {{"type", "sphere"}, {"position", {2, 1, 2}}};
    for (int i = 0; i <= kMaxObjects; ++i)
        j["objects"].push_back(object);
    expectRefused(j, "objects", "1025 objects; at most 1024");
}

TEST(StabilityLimits, NumbersThatWouldOverflowFloatsAreRefused) {
    Json j = emptyLevel();
    j["cells"].push_back(cellJson(0, 0));
    j["lights"] = {{{"type", "point"}, {"position", {2, 2, 2}}, {"intensity", {1, 1e13, 1}}}};
    expectRefused(j, "lights[0].intensity[1]", "above the limit");
    j["lights"] = {{{"type", "point"}, {"position", {2, -1e10, 2}}, {"intensity", {1, 1, 1}}}};
    expectRefused(j, "lights[0].position[1]", "out of range");
    j["lights"] = Json::array();
    j["objects"] = {{{"type", "sphere"}, {"position", {1e300, 1, 2}}}};
    expectRefused(j, "objects[0].position[0]", "out of range");
    j["objects"] = {{{"type", "sphere"}, {"position", {1, 1, 2}}, {"radius", 1e12}}};
    expectRefused(j, "objects[0].radius", "at most");
    j["objects"] = Json::array();
    j["cell_size"] = 1e-300;
    expectRefused(j, "cell_size", "at least 0.01");
}

TEST(StabilityLimits, DeepNestingIsRefusedBeforeParsing) {
    std::string text = R"({"format": "mrt-level", "version": 1, "cells": [], "extra": )";
    for (int i = 0; i < 100000; ++i)
        text += '[';
    text += std::string(100000, ']') + "}";
    const Result<Level> r = parseLevel(text, "deep.json");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().find("deep.json: JSON nested deeper than 64 levels"), std::string::npos)
        << r.error();
    // Brackets inside strings do not count.
    const std::string quoted = R"({"format": "mrt-level", "version": 1, "cells": [], "note": ")" +
                               std::string(1000, '[') + R"("})";
    EXPECT_TRUE(parseLevel(quoted, "deep.json").ok());
}

TEST(StabilityLimits, OversizedFileIsRefusedBeforeReading) {
    const std::string path = tempPath("huge.json");
    {
        std::ofstream f(path);
        f << emptyLevel().dump();
    }
    fs::resize_file(path, static_cast<std::uintmax_t>(kMaxLevelFileBytes) + 1); // sparse
    const Result<Level> r = loadLevel(path);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error(), path + ": file of 67108865 bytes; level files are at most 67108864 bytes");
    fs::remove(path);
}

TEST(StabilityLimits, CliRefusalNamesTheFileAndTheField) {
    Json j = emptyLevel();
    j["cells"].push_back(cellJson(0, 0));
    j["cells"].push_back(cellJson(300, 0));
    const std::string path = tempPath("wide.json");
    std::ofstream(path) << j.dump();
    const CliRun validate = runMrt("validate " + path);
    EXPECT_EQ(validate.exitCode, 2);
    EXPECT_EQ(validate.err, "mrt: " + path + ": cells[1]: cell (300, 0) makes the level 301 x 1 cells; at "
                                   "most 256 along x and along z\n");
    const CliRun solve = runMrt("solve " + path + " --method mrt");
    EXPECT_EQ(solve.exitCode, 2);
    EXPECT_NE(solve.err.find(path + ": cells[1]"), std::string::npos) << solve.err;
    fs::remove(path);
}

TEST(StabilityLimits, ResolutionFlagThatWouldExhaustMemoryIsRefusedByEveryEntryPoint) {
    // A 100 x 100 level is fine at the default resolution but not at --resolution 16
    // (16 million vertices): `mrt solve` and the Relighter (editor, scripts, `mrt render`)
    // refuse it before building the mesh, naming where the resolution came from.
    Json j = emptyLevel();
    for (int z = 0; z < 100; ++z)
        for (int x = 0; x < 100; ++x)
            j["cells"].push_back(cellJson(x, z, "dead_end"));
    const std::string path = tempPath("wide100.json");
    std::ofstream(path) << j.dump();
    const CliRun solve = runMrt("solve " + path + " --method mrt --resolution 16");
    EXPECT_EQ(solve.exitCode, 2);
    EXPECT_NE(solve.err.find(path + ": --resolution: 10000 cells at resolution 16"),
              std::string::npos)
        << solve.err;
    fs::remove(path);
    const Result<Level> level = parseLevel(j.dump(), "wide100.json");
    ASSERT_TRUE(level.ok()) << level.error();
    RelightSettings settings;
    settings.resolution = 16;
    Relighter relighter;
    const auto lit = relighter.relight(*level, settings);
    ASSERT_FALSE(lit.ok());
    EXPECT_NE(lit.error().find("settings.resolution: 10000 cells at resolution 16"),
              std::string::npos)
        << lit.error();
}

TEST(StabilityLimits, A64By64MazeLoadsRelightsAndRenders) {
    // Save a 64 x 64 perfect maze, load it back through the checks, light it by MRT at the
    // default resolution (about 1.3 million vertices), and render it with `mrt render`.
    const Level maze = perfectMaze(64, 64, 64);
    const std::string path = tempPath("maze64.json");
    ASSERT_TRUE(saveLevel(maze, path).ok());
    const auto t0 = std::chrono::steady_clock::now();
    const Result<Level> loaded = loadLevel(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error();
    ASSERT_EQ(loaded->cells.size(), 64u * 64u);
    const auto t1 = std::chrono::steady_clock::now();

    const std::string dir = tempPath("cache");
    fs::remove_all(dir);
    ModuleCache cache(dir, PrecomputeSettings{});
    const LevelMesh mesh(*loaded, kDefaultResolution);
    RayScene scene(mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, loaded->lights);
    const auto t2 = std::chrono::steady_clock::now();
    const MrtSolver solver(*loaded, mesh, cache, MrtSettings{});
    const auto t3 = std::chrono::steady_clock::now();
    const MrtResult r = solver.relight(direct);
    const auto t4 = std::chrono::steady_clock::now();
    fs::remove_all(dir);
    auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    std::printf("64 x 64 maze: %zu vertices, %zu lights; load %.0f ms, mesh + direct %.0f ms, "
                "operators (incl. precompute) %.0f ms, relight %.0f ms (%d iterations)\n",
                mesh.vertices().size(), loaded->lights.size(), ms(t0, t1), ms(t1, t2), ms(t2, t3),
                ms(t3, t4), r.iterations);
    EXPECT_TRUE(r.converged);
    ASSERT_EQ(r.indirect.size(), mesh.vertices().size());
    double lit = 0;
    for (const Vec3& v : r.indirect) {
        ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));
        lit += mean(v) > 0 ? 1 : 0;
    }
    // Sixteen lights in a perfect maze: light is carried on along the corridors, so a good
    // part of the maze is lit.
    EXPECT_GT(lit, 0.1 * static_cast<double>(r.indirect.size()));
    // It renders headless (when the editor, hence `mrt render`, is built): a PNG comes out.
    // (`mrt render --help` answers 0 in every build: the top-level help.)
    if (MRT_WITH_RENDER) {
        const std::string png = tempPath("maze64.png");
        const std::string cmd = "MRT_CACHE_DIR='" + tempPath("render-cache") + "' " +
                                std::string(MRT_BIN_DIR) + "/mrt render '" + path + "' -o '" +
                                png + "' --width 320 --height 180 >/dev/null 2>&1";
        const int status = std::system(cmd.c_str());
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
        EXPECT_GT(fs::exists(png) ? fs::file_size(png) : 0, 1000u);
        fs::remove(png);
        fs::remove_all(tempPath("render-cache"));
    }
    fs::remove(path);
}
