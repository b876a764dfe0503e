#include "mrt/level/LevelIO.h"

#include "mrt/util/AtomicFile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace mrt {
namespace {

namespace fs = std::filesystem;

const char* const kSource = "test.json";

/// A level using every field of the format.
const char* const kFullLevel = R"({
  "format": "mrt-level", "version": 1, "name": "Test hall", "cell_size": 3.5,
  "materials": {"floor": [0.6, 0.6, 0.6], "ceiling": [0.7, 0.7, 0.7], "wall": [0.5, 0.25, 0.125]},
  "cells": [
    {"x": 0, "z": 0, "module": "corridor", "rotation": 90, "material": {"wall": [0.8, 0.1, 0.1]}},
    {"x": 1, "z": 0, "module": "dead_end"},
    {"x": -2, "z": 5, "module": "corner", "rotation": 270},
    {"x": 0, "z": 1, "module": "tee", "rotation": 180},
    {"x": 0, "z": -1, "module": "cross"}
  ],
  "lights": [
    {"type": "point", "position": [2, 2, 2], "intensity": [10, 9, 8]},
    {"type": "spot", "position": [6, 3, 2], "direction": [0, -2, 0], "intensity": [40, 40, 40],
     "inner_angle": 15, "outer_angle": 30}
  ],
  "objects": [{"type": "sphere", "position": [2, 1, 6], "radius": 0.25}],
  "settings": {"probe_grid": 4, "exposure": -1.5}
})";

/// Smallest valid level: everything else takes its default.
const char* const kMinimalLevel = R"({"format": "mrt-level", "version": 1, "cells": []})";

Json minimalJson() {
    return Json::parse(kMinimalLevel);
}

Json oneCellJson() {
    Json j = minimalJson();
    j["cells"].push_back({{"x", 0}, {"z", 0}, {"module", "cross"}});
    return j;
}

Json oneLightJson(Json light) {
    Json j = minimalJson();
    j["lights"] = Json::array({std::move(light)});
    return j;
}

Json pointLight() {
    return {{"type", "point"}, {"position", {1, 2, 3}}, {"intensity", {1, 1, 1}}};
}

Json spotLight() {
    return {{"type", "spot"},         {"position", {1, 2, 3}}, {"direction", {0, -1, 0}},
            {"intensity", {1, 1, 1}}, {"inner_angle", 20},     {"outer_angle", 35}};
}

/// Parse `text` expecting a refusal whose message is "test.json: <path>: ..." and mentions `word`.
void expectTextRefused(const std::string& text, const std::string& path, const std::string& word) {
    Result<Level> result = parseLevel(text, kSource);
    ASSERT_FALSE(result.ok()) << "accepted: " << text;
    const std::string& message = result.error();
    std::string prefix = std::string(kSource) + ": " + path + ": ";
    EXPECT_EQ(message.rfind(prefix, 0), 0u)
        << "message: " << message << "\nwanted prefix: " << prefix;
    EXPECT_NE(message.find(word), std::string::npos)
        << "message: " << message << "\nwanted: " << word;
}

void expectRefused(const Json& j, const std::string& path, const std::string& word) {
    expectTextRefused(j.dump(), path, word);
}

void expectLevelsEqual(const Level& a, const Level& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.cellSize, b.cellSize);
    EXPECT_TRUE(a.materials == b.materials);
    ASSERT_EQ(a.cells.size(), b.cells.size());
    for (std::size_t i = 0; i < a.cells.size(); ++i) {
        SCOPED_TRACE("cell " + std::to_string(i));
        const Cell& ca = a.cells[i];
        const Cell& cb = b.cells[i];
        EXPECT_EQ(ca.x, cb.x);
        EXPECT_EQ(ca.z, cb.z);
        EXPECT_EQ(ca.module, cb.module);
        EXPECT_EQ(ca.rotation, cb.rotation);
        EXPECT_EQ(ca.material.floor, cb.material.floor);
        EXPECT_EQ(ca.material.ceiling, cb.material.ceiling);
        EXPECT_EQ(ca.material.wall, cb.material.wall);
        EXPECT_EQ(ca.material.extra, cb.material.extra);
        EXPECT_EQ(ca.extra, cb.extra);
    }
    ASSERT_EQ(a.lights.size(), b.lights.size());
    for (std::size_t i = 0; i < a.lights.size(); ++i) {
        SCOPED_TRACE("light " + std::to_string(i));
        const Light& la = a.lights[i];
        const Light& lb = b.lights[i];
        EXPECT_EQ(la.type, lb.type);
        EXPECT_EQ(la.position, lb.position);
        EXPECT_EQ(la.intensity, lb.intensity);
        EXPECT_EQ(la.direction, lb.direction);
        EXPECT_EQ(la.innerAngle, lb.innerAngle);
        EXPECT_EQ(la.outerAngle, lb.outerAngle);
        EXPECT_EQ(la.extra, lb.extra);
    }
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
        SCOPED_TRACE("object " + std::to_string(i));
        EXPECT_EQ(a.objects[i].type, b.objects[i].type);
        EXPECT_EQ(a.objects[i].position, b.objects[i].position);
        EXPECT_EQ(a.objects[i].radius, b.objects[i].radius);
        EXPECT_EQ(a.objects[i].extra, b.objects[i].extra);
    }
    EXPECT_EQ(a.settings, b.settings);
    EXPECT_EQ(a.extra, b.extra);
}

/// A fresh, empty folder for one test, removed afterwards.
class LevelFileTest : public ::testing::Test {
protected:
    void SetUp() override {
        const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
        m_dir = fs::path(::testing::TempDir()) /
                ("mrt_level_io_" + std::to_string(::getpid()) + "_" + info->name());
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
    }
    void TearDown() override { fs::remove_all(m_dir); }

    fs::path m_dir;
};

// ---- Valid levels -----------------------------------------------------------------------------

TEST(LevelIO, ParsesEveryField) {
    Result<Level> result = parseLevel(kFullLevel, kSource);
    ASSERT_TRUE(result.ok()) << result.error();
    const Level& level = *result;

    EXPECT_EQ(level.name, "Test hall");
    EXPECT_EQ(level.cellSize, 3.5);
    EXPECT_EQ(level.materials.floor, Vec3(0.6, 0.6, 0.6));
    EXPECT_EQ(level.materials.ceiling, Vec3(0.7, 0.7, 0.7));
    EXPECT_EQ(level.materials.wall, Vec3(0.5, 0.25, 0.125));

    ASSERT_EQ(level.cells.size(), 5u);
    EXPECT_EQ(level.cells[0].x, 0);
    EXPECT_EQ(level.cells[0].z, 0);
    EXPECT_EQ(level.cells[0].module, ModuleType::Corridor);
    EXPECT_EQ(level.cells[0].rotation, 90);
    EXPECT_EQ(level.cells[0].material.wall, Vec3(0.8, 0.1, 0.1));
    EXPECT_FALSE(level.cells[0].material.floor.has_value());
    EXPECT_FALSE(level.cells[0].material.ceiling.has_value());
    EXPECT_EQ(level.cells[1].module, ModuleType::DeadEnd);
    EXPECT_EQ(level.cells[1].rotation, 0);
    EXPECT_TRUE(level.cells[1].material.empty());
    EXPECT_EQ(level.cells[2].x, -2);
    EXPECT_EQ(level.cells[2].z, 5);
    EXPECT_EQ(level.cells[2].module, ModuleType::Corner);
    EXPECT_EQ(level.cells[2].rotation, 270);
    EXPECT_EQ(level.cells[3].module, ModuleType::Tee);
    EXPECT_EQ(level.cells[3].rotation, 180);
    EXPECT_EQ(level.cells[4].module, ModuleType::Cross);
    EXPECT_EQ(level.cells[4].z, -1);

    ASSERT_EQ(level.lights.size(), 2u);
    EXPECT_EQ(level.lights[0].type, LightType::Point);
    EXPECT_EQ(level.lights[0].position, Vec3(2, 2, 2));
    EXPECT_EQ(level.lights[0].intensity, Vec3(10, 9, 8));
    EXPECT_EQ(level.lights[1].type, LightType::Spot);
    EXPECT_EQ(level.lights[1].position, Vec3(6, 3, 2));
    EXPECT_EQ(level.lights[1].direction, Vec3(0, -1, 0)) << "direction is normalized";
    EXPECT_EQ(level.lights[1].intensity, Vec3(40, 40, 40));
    EXPECT_EQ(level.lights[1].innerAngle, 15);
    EXPECT_EQ(level.lights[1].outerAngle, 30);

    ASSERT_EQ(level.objects.size(), 1u);
    EXPECT_EQ(level.objects[0].type, ObjectType::Sphere);
    EXPECT_EQ(level.objects[0].position, Vec3(2, 1, 6));
    EXPECT_EQ(level.objects[0].radius, 0.25);

    EXPECT_EQ(level.settings, Json::parse(R"({"probe_grid": 4, "exposure": -1.5})"));
    EXPECT_TRUE(level.extra.empty());
}

TEST(LevelIO, MinimalLevelTakesDefaults) {
    Result<Level> result = parseLevel(kMinimalLevel, kSource);
    ASSERT_TRUE(result.ok()) << result.error();
    Level defaults;
    expectLevelsEqual(*result, defaults);
}

TEST(LevelIO, SpotAnglesDefault) {
    Json light = spotLight();
    light.erase("inner_angle");
    light.erase("outer_angle");
    Result<Level> result = parseLevel(oneLightJson(light).dump(), kSource);
    ASSERT_TRUE(result.ok()) << result.error();
    EXPECT_EQ(result->lights[0].innerAngle, 20);
    EXPECT_EQ(result->lights[0].outerAngle, 35);
}

TEST(LevelIO, CellLookupAndAlbedoOverride) {
    Result<Level> result = parseLevel(kFullLevel, kSource);
    ASSERT_TRUE(result.ok()) << result.error();
    const Level& level = *result;
    EXPECT_EQ(level.findCell(-2, 5), 2);
    EXPECT_EQ(level.findCell(7, 7), -1);
    EXPECT_EQ(level.albedo(0, SurfaceGroup::Wall), Vec3(0.8, 0.1, 0.1));
    EXPECT_EQ(level.albedo(0, SurfaceGroup::Floor), Vec3(0.6, 0.6, 0.6));
    EXPECT_EQ(level.albedo(1, SurfaceGroup::Wall), Vec3(0.5, 0.25, 0.125));
    EXPECT_STREQ(surfaceGroupName(SurfaceGroup::Ceiling), "ceiling");
}

TEST(LevelIO, RoundTripIsExact) {
    Result<Level> first = parseLevel(kFullLevel, kSource);
    ASSERT_TRUE(first.ok()) << first.error();
    // Values with no short decimal form must come back bit for bit.
    first->cellSize = 1.0 / 3.0;
    first->lights[0].position = Vec3(0.1 + 0.2, -1e-300, 12345.678901234567);
    first->lights[1].direction = normalize(Vec3(1, -3, 0.7));
    first->objects[0].radius = std::nextafter(0.5, 1.0);

    Result<Level> second = parseLevel(levelToJson(*first).dump(), kSource);
    ASSERT_TRUE(second.ok()) << second.error();
    expectLevelsEqual(*first, *second);
}

TEST(LevelIO, UnknownKeysSurviveInOrder) {
    Json j = Json::parse(kFullLevel);
    j["editor_camera"] = {{"yaw", 30}, {"pitch", -10}};
    j["author"] = "someone";
    j["materials"]["trim"] = {0.1, 0.2, 0.3};
    j["cells"][0]["tag"] = "entrance";
    j["cells"][0]["material"]["shininess"] = 3;
    j["cells"][1]["material"] = {{"note", "plain"}};
    j["lights"][1]["flicker"] = true;
    j["objects"][0]["label"] = "ball";

    Result<Level> first = parseLevel(j.dump(), kSource);
    ASSERT_TRUE(first.ok()) << first.error();
    EXPECT_EQ(first->cells[0].extra, Json::parse(R"({"tag": "entrance"})"));
    EXPECT_EQ(first->cells[0].material.extra, Json::parse(R"({"shininess": 3})"));
    EXPECT_EQ(first->lights[1].extra, Json::parse(R"({"flicker": true})"));
    EXPECT_EQ(first->objects[0].extra, Json::parse(R"({"label": "ball"})"));

    Json saved = levelToJson(*first);
    // Top-level: known keys in format order, then unknown keys in file order.
    std::vector<std::string> keys;
    for (auto it = saved.begin(); it != saved.end(); ++it)
        keys.push_back(it.key());
    std::vector<std::string> expectedKeys = {"format",    "version",       "name",   "cell_size",
                                             "materials", "cells",         "lights", "objects",
                                             "settings",  "editor_camera", "author"};
    EXPECT_EQ(keys, expectedKeys);
    EXPECT_EQ(saved["editor_camera"], j["editor_camera"]);
    EXPECT_EQ(saved["author"], "someone");
    EXPECT_EQ(saved["materials"]["trim"], j["materials"]["trim"]);
    EXPECT_EQ(saved["cells"][0]["tag"], "entrance");
    EXPECT_EQ(saved["cells"][0]["material"]["shininess"], 3);
    EXPECT_EQ(saved["cells"][1]["material"]["note"], "plain");
    EXPECT_EQ(saved["lights"][1]["flicker"], true);
    EXPECT_EQ(saved["objects"][0]["label"], "ball");

    Result<Level> second = parseLevel(saved.dump(), kSource);
    ASSERT_TRUE(second.ok()) << second.error();
    expectLevelsEqual(*first, *second);
    EXPECT_EQ(levelToJson(*second), saved);
}

TEST(LevelIO, LightsWriteOnlyTheirOwnFields) {
    Result<Level> level = parseLevel(kFullLevel, kSource);
    ASSERT_TRUE(level.ok()) << level.error();
    Json saved = levelToJson(*level);
    EXPECT_FALSE(saved["lights"][0].contains("direction"));
    EXPECT_FALSE(saved["lights"][0].contains("inner_angle"));
    EXPECT_FALSE(saved["lights"][0].contains("outer_angle"));
    EXPECT_TRUE(saved["lights"][1].contains("direction"));
    EXPECT_EQ(saved["lights"][1]["outer_angle"], 30.0);
}

// ---- Refusals: one per rule -------------------------------------------------------------------

TEST(LevelIORefuses, NewerVersion) {
    Json j = minimalJson();
    j["version"] = kLevelFormatVersion + 1;
    expectRefused(j, "version", "newer than this build supports");
}

TEST(LevelIORefuses, VersionZero) {
    Json j = minimalJson();
    j["version"] = 0;
    expectRefused(j, "version", "version 0");
}

TEST(LevelIORefuses, WrongFormat) {
    Json j = minimalJson();
    j["format"] = "mrt-module";
    expectRefused(j, "format", "mrt-level");
}

TEST(LevelIORefuses, MissingCells) {
    Json j = minimalJson();
    j.erase("cells");
    expectRefused(j, "cells", "missing");
}

TEST(LevelIORefuses, MissingLightPosition) {
    Json light = pointLight();
    light.erase("position");
    expectRefused(oneLightJson(light), "lights[0].position", "missing");
}

TEST(LevelIORefuses, StringRotation) {
    Json j = oneCellJson();
    j["cells"][0]["rotation"] = "90";
    expectRefused(j, "cells[0].rotation", "expected an integer, got string");
    j["cells"][0]["rotation"] = 90.0;
    expectRefused(j, "cells[0].rotation", "expected an integer, got number 90.0");
}

TEST(LevelIORefuses, Rotation45) {
    Json j = oneCellJson();
    j["cells"][0]["rotation"] = 45;
    expectRefused(j, "cells[0].rotation", "0, 90, 180, 270");
}

TEST(LevelIORefuses, UnknownModule) {
    Json j = oneCellJson();
    j["cells"][0]["module"] = "spiral";
    expectRefused(j, "cells[0].module", "spiral");
    expectRefused(j, "cells[0].module", "dead_end, corridor, corner, tee, cross");
}

TEST(LevelIORefuses, DuplicateCell) {
    Json j = minimalJson();
    j["cells"] = Json::parse(R"([{"x": 0, "z": 0, "module": "cross"},
                                 {"x": 2, "z": 0, "module": "cross"},
                                 {"x": 1, "z": 0, "module": "cross"},
                                 {"x": 2, "z": 0, "module": "tee"}])");
    expectRefused(j, "cells[3]", "duplicate cell (2, 0), already given by cells[1]");
}

TEST(LevelIORefuses, NonFiniteNumber) {
    // nlohmann reads 1e999 as an overflow, not as infinity.
    expectTextRefused(R"({"format": "mrt-level", "version": 1, "cells": [], "cell_size": 1e999})",
                      "cell_size", "finite");
    expectTextRefused(R"({"format": "mrt-level", "version": 1, "cells": [],
                          "lights": [{"type": "point", "position": [1, -1e999, 2],
                                      "intensity": [1, 1, 1]}]})",
                      "lights[0].position[1]", "finite");
}

TEST(LevelIORefuses, AlbedoOfOne) {
    Json j = minimalJson();
    j["materials"] = {{"wall", {0.5, 1.0, 0.5}}};
    expectRefused(j, "materials.wall[1]", "energy conservation");

    Json cell = oneCellJson();
    cell["cells"][0]["material"] = {{"floor", {1.5, 0.5, 0.5}}};
    expectRefused(cell, "cells[0].material.floor[0]", "below 1");
}

TEST(LevelIORefuses, NegativeIntensity) {
    Json light = pointLight();
    light["intensity"] = {1, 1, -0.5};
    expectRefused(oneLightJson(light), "lights[0].intensity[2]", "negative");
}

TEST(LevelIORefuses, InnerAngleAboveOuter) {
    Json light = spotLight();
    light["inner_angle"] = 40;
    light["outer_angle"] = 30;
    expectRefused(oneLightJson(light), "lights[0].inner_angle", "larger than outer_angle");

    light["inner_angle"] = 10;
    light["outer_angle"] = 90;
    expectRefused(oneLightJson(light), "lights[0].outer_angle", "below 90");
}

TEST(LevelIORefuses, ZeroLengthSpotDirection) {
    Json light = spotLight();
    light["direction"] = {0, 0, 0};
    expectRefused(oneLightJson(light), "lights[0].direction", "zero length");
}

TEST(LevelIORefuses, NegativeRadius) {
    Json j = minimalJson();
    j["objects"] = Json::parse(R"([{"type": "sphere", "position": [0, 1, 0], "radius": -1}])");
    expectRefused(j, "objects[0].radius", "above 0");
}

TEST(LevelIORefuses, ZeroCellSize) {
    Json j = minimalJson();
    j["cell_size"] = 0;
    expectRefused(j, "cell_size", "above 0");
}

TEST(LevelIORefuses, SyntaxError) {
    // A comma is missing after the first member of cells[0].
    const std::string text = R"({"format": "mrt-level", "version": 1, "cells": [{"x": 0 "z": 0}]})";
    Result<Level> result = parseLevel(text, kSource);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.error().rfind("test.json: cells[0]: invalid JSON at byte ", 0), 0u)
        << result.error();
    EXPECT_NE(result.error().find("parse error"), std::string::npos) << result.error();

    Result<Level> empty = parseLevel("", kSource);
    ASSERT_FALSE(empty.ok());
    EXPECT_EQ(empty.error().rfind("test.json: invalid JSON at byte ", 0), 0u) << empty.error();
}

TEST(LevelIORefuses, TopLevelNotAnObject) {
    Result<Level> result = parseLevel("[1, 2]", kSource);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.error(), "test.json: expected a JSON object at the top level, got array");
}

// ---- Files ------------------------------------------------------------------------------------

TEST_F(LevelFileTest, SaveThenLoadIsEqual) {
    Result<Level> level = parseLevel(kFullLevel, kSource);
    ASSERT_TRUE(level.ok()) << level.error();
    std::string path = (m_dir / "hall.json").string();

    Status saved = saveLevel(*level, path);
    ASSERT_TRUE(saved.ok()) << saved.error();
    Result<Level> loaded = loadLevel(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error();
    expectLevelsEqual(*level, *loaded);

    // The file holds exactly levelToJson, with short arrays kept on one line for hand editing.
    Result<std::string> text = readFile(path);
    ASSERT_TRUE(text.ok()) << text.error();
    EXPECT_EQ(Json::parse(*text), levelToJson(*level));
    EXPECT_NE(text->find(R"("floor": [0.6, 0.6, 0.6])"), std::string::npos) << *text;
}

TEST_F(LevelFileTest, SaveReplacesExistingFileWithoutLeftovers) {
    std::string path = (m_dir / "hall.json").string();
    ASSERT_TRUE(writeFileAtomically(path, "old contents, not a level").ok());

    Result<Level> level = parseLevel(kFullLevel, kSource);
    ASSERT_TRUE(level.ok()) << level.error();
    Status saved = saveLevel(*level, path);
    ASSERT_TRUE(saved.ok()) << saved.error();

    Result<Level> loaded = loadLevel(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error();
    expectLevelsEqual(*level, *loaded);

    std::vector<std::string> names;
    for (const fs::directory_entry& entry : fs::directory_iterator(m_dir))
        names.push_back(entry.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"hall.json"});
}

TEST_F(LevelFileTest, LoadErrorsNameTheFile) {
    std::string missing = (m_dir / "missing.json").string();
    Result<Level> result = loadLevel(missing);
    ASSERT_FALSE(result.ok());
    EXPECT_NE(result.error().find("cannot open " + missing), std::string::npos) << result.error();

    std::string bad = (m_dir / "bad.json").string();
    ASSERT_TRUE(
        writeFileAtomically(bad, R"({"format": "mrt-level", "version": 9, "cells": []})").ok());
    Result<Level> newer = loadLevel(bad);
    ASSERT_FALSE(newer.ok());
    EXPECT_EQ(newer.error().rfind(bad + ": version: ", 0), 0u) << newer.error();
}

} // namespace
} // namespace mrt
