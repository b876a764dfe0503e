#include "mrt/level/LevelWarnings.h"

#include "TestLevels.h"

#include <gtest/gtest.h>

namespace mrt {
namespace {

using test::cell;

std::vector<WarningKind> kinds(const Level& level) {
    std::vector<WarningKind> out;
    for (const LevelWarning& w : levelWarnings(level))
        out.push_back(w.kind);
    return out;
}

TEST(LevelWarnings, AClosedMazeHasNone) {
    EXPECT_TRUE(levelWarnings(test::closedRoom(0.5)).empty());
    EXPECT_TRUE(levelWarnings(test::smallMaze()).empty());
}

TEST(LevelWarnings, OpenSideOntoNothingOrOntoAWall) {
    Level level;
    level.cells = {cell(0, 0, ModuleType::Corridor, 90), cell(1, 0, ModuleType::DeadEnd, 0)};
    const std::vector<LevelWarning> warnings = levelWarnings(level);
    // (0, 0) opens west onto nothing and east onto the west wall of (1, 0); (1, 0) opens north.
    ASSERT_EQ(warnings.size(), 3u);
    EXPECT_EQ(warnings[0].kind, WarningKind::LightEscapes);
    EXPECT_EQ(warnings[0].side, Side::East);
    EXPECT_EQ(warnings[0].message,
              "cell (0, 0): the open east side meets the wall of cell (1, 0): light escapes there");
    EXPECT_EQ(warnings[1].side, Side::West);
    EXPECT_EQ(warnings[1].message,
              "cell (0, 0): the open west side has no neighbour: light escapes there");
    EXPECT_EQ(warnings[2].cellX, 1);
    EXPECT_EQ(warnings[2].side, Side::North);
}

TEST(LevelWarnings, LightsInWallsAndOutside) {
    Level level = test::closedRoom(0.5); // x in [0, 8], z in [0, 4], open between the cells
    level.lights.clear();
    const double s = level.cellSize;
    const double margin = kLightSurfaceMargin * s;
    level.lights.push_back(test::pointLight({2, 2, 2}, {1, 1, 1}));                // fine
    level.lights.push_back(test::pointLight({4, 2, 2}, {1, 1, 1}));                // open boundary
    level.lights.push_back(test::pointLight({2, 2, 0.5 * margin}, {1, 1, 1}));     // north wall
    level.lights.push_back(test::pointLight({8 - 0.5 * margin, 2, 2}, {1, 1, 1})); // east wall
    level.lights.push_back(test::pointLight({2, 2, 1.5 * margin}, {1, 1, 1}));     // near, not in
    level.lights.push_back(test::pointLight({2, s - 0.5 * margin, 2}, {1, 1, 1})); // ceiling
    level.lights.push_back(test::pointLight({9, 2, 2}, {1, 1, 1}));                // outside
    level.lights.push_back(test::pointLight({2, -0.1, 2}, {1, 1, 1}));             // under floor
    const std::vector<LevelWarning> warnings = levelWarnings(level);
    ASSERT_EQ(warnings.size(), 5u);
    EXPECT_EQ(warnings[0].index, 2);
    EXPECT_EQ(warnings[0].kind, WarningKind::LightInWall);
    EXPECT_EQ(warnings[0].side, Side::North);
    EXPECT_EQ(warnings[1].index, 3);
    EXPECT_EQ(warnings[1].side, Side::East);
    EXPECT_EQ(warnings[1].cellX, 1);
    EXPECT_EQ(warnings[2].index, 5);
    EXPECT_NE(warnings[2].message.find("inside the ceiling of cell (0, 0)"), std::string::npos)
        << warnings[2].message;
    EXPECT_EQ(warnings[3].index, 6);
    EXPECT_EQ(warnings[3].kind, WarningKind::LightOutside);
    EXPECT_EQ(warnings[3].message, "light 6 at (9, 2, 2) is outside every cell: it lights nothing");
    EXPECT_EQ(warnings[4].index, 7);
    EXPECT_EQ(warnings[4].kind, WarningKind::LightOutside);
}

TEST(LevelWarnings, ALightBehindTheNeighboursWallIsInIt) {
    // (0, 0) is open east, (1, 0) is a dead end open north: its west wall sits at x = 4.
    Level level;
    level.cells = {cell(0, 0, ModuleType::DeadEnd, 90), cell(1, 0, ModuleType::DeadEnd, 0)};
    level.lights.push_back(test::pointLight({3.99, 2, 2}, {1, 1, 1}));
    std::vector<WarningKind> k = kinds(level);
    ASSERT_EQ(k.size(), 3u); // two open sides (east onto a wall, north onto nothing), one light
    EXPECT_EQ(k[2], WarningKind::LightInWall);
}

TEST(LevelWarnings, ALightOnTheOuterFaceOfTheLevelsEdgeWallIsInIt) {
    // A dead end turned 180 (open south) alone: its east wall is the level's edge at x = 4.
    // A light exactly on that plane (or a hair outside it) rounds to the empty cell (1, 0);
    // it sits in the wall of (0, 0), not outside every cell. (The random-level sweep met one:
    // a spot light at x = 4.0 on a clang build, rel_rmse 2.0 against the reference.)
    Level level;
    level.cells = {cell(0, 0, ModuleType::DeadEnd, 180)};
    level.lights.push_back(test::pointLight({4.0, 1.9, 1.3}, {1, 1, 1}));
    level.lights.push_back(test::pointLight({4.0 + 1e-9, 1.9, 1.3}, {1, 1, 1}));
    level.lights.push_back(test::pointLight({4.5, 1.9, 1.3}, {1, 1, 1})); // really outside
    int inWall = 0, outside = 0;
    for (const LevelWarning& w : levelWarnings(level)) {
        if (w.kind == WarningKind::LightInWall) {
            ++inWall;
            EXPECT_EQ(w.side, Side::East);
            EXPECT_EQ(w.cellX, 0);
            EXPECT_LT(w.index, 2);
        }
        if (w.kind == WarningKind::LightOutside) {
            ++outside;
            EXPECT_EQ(w.index, 2);
        }
    }
    EXPECT_EQ(inWall, 2);
    EXPECT_EQ(outside, 1);
}

TEST(LevelWarnings, ObjectsOutsideTheLevel) {
    Level level = test::closedRoom(0.5);
    Object inside, outside, above;
    inside.position = {6, 1, 2};
    outside.position = {6, 1, -2};
    above.position = {2, 4.5, 2};
    level.objects = {inside, outside, above};
    const std::vector<LevelWarning> warnings = levelWarnings(level);
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_EQ(warnings[0].kind, WarningKind::ObjectOutside);
    EXPECT_EQ(warnings[0].index, 1);
    EXPECT_EQ(warnings[0].message,
              "object 1 at (6, 1, -2) is outside the level: no probe lights it");
    EXPECT_EQ(warnings[1].index, 2);
}

} // namespace
} // namespace mrt
