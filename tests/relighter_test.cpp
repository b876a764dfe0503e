// The Relighter's simulation plan: every skip is exact. A relight after an edit equals a
// fresh relight of the edited level, and the plan says what ran.
#include "TestLevels.h"

#include "mrt/runtime/Relighter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

RelightSettings mrtSettings() {
    static const std::string dir =
        (fs::temp_directory_path() / ("mrt-relighter-test-" + std::to_string(getpid()))).string();
    static const struct Cleanup {
        ~Cleanup() { fs::remove_all(dir); }
    } cleanup;
    RelightSettings s;
    s.resolution = 4;
    s.cacheDir = dir;
    return s;
}

double maxRelativeDifference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double maxValue = 0, maxDiff = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            maxValue = std::max(maxValue, std::abs(b[i][c]));
            maxDiff = std::max(maxDiff, std::abs(a[i][c] - b[i][c]));
        }
    return maxValue > 0 ? maxDiff / maxValue : maxDiff;
}

/// Relight `level` with a fresh Relighter: the everything-on path.
std::shared_ptr<const LevelLighting> fresh(const Level& level, const RelightSettings& s) {
    Relighter r;
    return *r.relight(level, s);
}

} // namespace

TEST(Relighter, EditsGiveWhatAFreshRelightGives) {
    const RelightSettings s = mrtSettings();
    Level level = test::smallMaze();
    Relighter live;
    auto first = *live.relight(level, s);
    EXPECT_EQ(first->plan["layout"], "rebuilt");
    EXPECT_EQ(first->plan["direct"]["recomputed"], 2);

    // Move one light: only it is recomputed, the layout and solver are reused.
    level.lights[1].position.x += 0.37;
    auto moved = *live.relight(level, s);
    EXPECT_EQ(moved->plan["layout"], "reused");
    EXPECT_EQ(moved->plan["solver"], "reused");
    EXPECT_EQ(moved->plan["direct"]["recomputed"], 1);
    auto reference = fresh(level, s);
    EXPECT_EQ(moved->direct, reference->direct); // bit for bit
    EXPECT_LE(maxRelativeDifference(moved->indirect, reference->indirect), 1e-6);

    // Add a light and rotate a module: the layout is rebuilt, the result is the fresh one.
    level.lights.push_back(test::pointLight({9.0, 2.0, 2.0}, {4, 4, 8}));
    level.cells[4].rotation = (level.cells[4].rotation + 90) % 360;
    auto edited = *live.relight(level, s);
    EXPECT_EQ(edited->plan["layout"], "rebuilt");
    reference = fresh(level, s);
    EXPECT_EQ(edited->direct, reference->direct);
    EXPECT_LE(maxRelativeDifference(edited->indirect, reference->indirect), 1e-6);
}

TEST(Relighter, NothingChangedCostsNothing) {
    const RelightSettings s = mrtSettings();
    const Level level = test::smallMaze();
    Relighter live;
    auto a = *live.relight(level, s);
    auto b = *live.relight(level, s);
    EXPECT_EQ(b->plan["layout"], "reused");
    EXPECT_EQ(b->plan["direct"]["recomputed"], 0);
    ASSERT_EQ(b->plan["skipped"].size(), 1u);
    EXPECT_NE(b->plan["skipped"][0].get<std::string>().find("nothing changed"), std::string::npos);
    EXPECT_EQ(a->indirect, b->indirect);
    EXPECT_TRUE(b->stages.empty());
}

TEST(Relighter, GreyLevelsRunOneChannelExactly) {
    RelightSettings s = mrtSettings();
    Level level = test::smallMaze();
    level.materials.wall = {0.5, 0.5, 0.5};
    for (Light& l : level.lights)
        l.intensity = {12, 12, 12};
    Relighter live;
    auto grey = *live.relight(level, s);
    EXPECT_EQ(grey->plan["channels"], 1);
    EXPECT_FALSE(grey->plan["probes"].get<bool>());
    // The same level with one light a hair off grey runs three channels; the difference is
    // only that hair.
    level.lights[0].intensity.z = 12 * (1 + 1e-9);
    auto three = *live.relight(level, s);
    EXPECT_EQ(three->plan["channels"], 3);
    EXPECT_LE(maxRelativeDifference(grey->indirect, three->indirect), 1e-6);
}

TEST(Relighter, LightsOnlyTouchTheCellsTheyCanReach) {
    // Two sealed rooms: a light in the first reaches only its two cells.
    Level level = test::closedRoom(0.5);
    level.cells.push_back(test::cell(2, 0, ModuleType::DeadEnd, 90));
    level.cells.push_back(test::cell(3, 0, ModuleType::DeadEnd, 270));
    Relighter live;
    auto lit = *live.relight(level, mrtSettings());
    EXPECT_EQ(lit->plan["direct"]["cells_lit"], 2);
    EXPECT_EQ(lit->plan["direct"]["cells_total"], 4);
    const LevelMesh& mesh = *lit->mesh;
    for (int cell : {2, 3})
        for (int i = 0; i < mesh.cellVertexCount(cell); ++i)
            ASSERT_EQ(lit->direct[mesh.cellFirstVertex(cell) + i], Vec3{});
}

TEST(Relighter, ALayoutEditRecomposesOnlyThePairsNearIt) {
    // A 6x6 maze of crosses (every cell open): rotating one cell at depth 2 changes the pair
    // links of the cells within two steps of it only (at most 13), all others are reused.
    Level level = test::uniformLevel({}, 0.5);
    for (int z = 0; z < 6; ++z)
        for (int x = 0; x < 6; ++x)
            level.cells.push_back(test::cell(x, z, ModuleType::Cross, 0));
    level.lights.push_back(test::pointLight({10, 2, 10}, {20, 20, 20}));
    RelightSettings s = mrtSettings();
    s.depth = 2;
    Relighter live;
    auto first = *live.relight(level, s);
    const int firstRecomposed = first->plan["pairs"]["cells_recomposed"];
    EXPECT_LT(firstRecomposed, 36); // identical neighbourhoods share one walk
    // Turn the centre cell into a tee: its open sides change.
    Cell& centre = level.cells[2 * 6 + 2];
    centre.module = ModuleType::Tee;
    auto edited = *live.relight(level, s);
    const int recomposed = edited->plan["pairs"]["cells_recomposed"];
    const int reused = edited->plan["pairs"]["cells_reused"];
    EXPECT_EQ(recomposed + reused, 36);
    EXPECT_LE(recomposed, 13);
    EXPECT_GE(recomposed, 1);
    // And the answer is the fresh one.
    auto reference = fresh(level, s);
    EXPECT_LE(maxRelativeDifference(edited->indirect, reference->indirect), 1e-6);
    EXPECT_EQ(edited->plan["pairs"]["neighbour_links"], reference->plan["pairs"]["neighbour_links"]);
    EXPECT_EQ(edited->plan["pairs"]["through_links"], reference->plan["pairs"]["through_links"]);
}
