#include "TestLevels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace mrt;

namespace {

std::vector<Vec3> directFor(const LevelMesh& mesh, const std::vector<Light>& lights) {
    RayScene scene(mesh);
    return computeDirectIrradiance(mesh, scene, lights);
}

} // namespace

TEST(DirectLight, MatchesInverseSquareCosineAtUnoccludedVertices) {
    const Level room = test::closedRoom(0.5);
    const Light& light = room.lights[0];
    LevelMesh mesh(room, 6);
    const auto direct = directFor(mesh, room.lights);
    const double rMin = minLightDistance(4.0, 6);
    int checked = 0;
    for (std::size_t i = 0; i < mesh.vertices().size(); ++i) {
        const LevelVertex& v = mesh.vertices()[i];
        const Vec3 d = light.position - v.position;
        const double r = length(d);
        const double cosTheta = dot(v.normal, d) / r;
        // A convex room: every vertex facing the light sees it.
        const double expected = cosTheta > 0 ? 20.0 * cosTheta / std::max(r * r, rMin * rMin) : 0;
        ASSERT_NEAR(direct[i].x, expected, 1e-12 * std::max(1.0, expected)) << "vertex " << i;
        checked += cosTheta > 0 && r > rMin;
    }
    EXPECT_GT(checked, 300);
}

TEST(DirectLight, ExactlyZeroBehindAWallAndLitInFrontOfIt) {
    // Two dead ends back to back: (0,0) opens west, (1,0) opens east; the shared side has
    // two coincident walls, the trap where a ray can hit the wrong one.
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::DeadEnd, 270),
                                      test::cell(1, 0, ModuleType::DeadEnd, 90)},
                                     0.5);
    level.lights.push_back(test::pointLight({2.0, 2.0, 2.0}, {10, 10, 10}));
    LevelMesh mesh(level, 6);
    const auto direct = directFor(mesh, level.lights);
    int litWall = 0;
    for (std::size_t i = 0; i < mesh.vertices().size(); ++i) {
        const LevelVertex& v = mesh.vertices()[i];
        if (v.cell == 1) {
            ASSERT_EQ(direct[i], Vec3{}) << "light leaked through the wall at vertex " << i;
        } else if (v.normal.x == -1.0) {
            // The lit side of the double wall: every vertex of it sees the light.
            EXPECT_GT(direct[i].x, 0.0) << "wall vertex " << i << " came out black";
            ++litWall;
        }
    }
    EXPECT_EQ(litWall, 49);
}

TEST(DirectLight, ShadowedAroundACorner) {
    // An L: (0,0) corner open east+south, (1,0) dead end open west, (0,1) dead end open north.
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::Corner, 90),
                                      test::cell(1, 0, ModuleType::DeadEnd, 270),
                                      test::cell(0, 1, ModuleType::DeadEnd, 0)},
                                     0.5);
    level.lights.push_back(test::pointLight({7.0, 2.0, 2.0}, {10, 10, 10})); // deep in the east arm
    LevelMesh mesh(level, 6);
    const auto direct = directFor(mesh, level.lights);
    // Walls are full height, so a floor point is in shadow exactly when the top-down line
    // from the light crosses z = 4 east of x = 4, where cell (1,0) has its south wall.
    int shadowed = 0, lit = 0;
    for (std::size_t i = 0; i < mesh.vertices().size(); ++i) {
        const LevelVertex& v = mesh.vertices()[i];
        if (v.cell != 2 || v.group != SurfaceGroup::Floor || v.position.z < 4.5)
            continue;
        const double t = (4.0 - 2.0) / (v.position.z - 2.0);
        const double xCross = 7.0 + t * (v.position.x - 7.0);
        if (xCross > 4.05) {
            EXPECT_EQ(direct[i], Vec3{}) << "vertex " << i;
            ++shadowed;
        } else if (xCross < 3.95) {
            EXPECT_GT(direct[i].x, 0.0) << "vertex " << i;
            ++lit;
        }
    }
    EXPECT_GT(shadowed, 5);
    EXPECT_GT(lit, 5);
}

TEST(DirectLight, LightOnASurfaceStaysFinite) {
    Level level = test::closedRoom(0.5);
    const double rMin = minLightDistance(4.0, 6);
    for (Vec3 p : {Vec3{2.0, 0.0, 2.0}, Vec3{0.0, 0.0, 0.0}, Vec3{4.0, 2.0, 2.0},
                   Vec3{2.0 + 1.0 / 3.0, 0.0, 2.0}, Vec3{8.0, 4.0, 4.0}}) {
        level.lights = {test::pointLight(p, {1e6, 1e6, 1e6})};
        LevelMesh mesh(level, 6);
        const auto direct = directFor(mesh, level.lights);
        for (const Vec3& e : direct) {
            ASSERT_TRUE(std::isfinite(e.x));
            ASSERT_GE(e.x, 0.0);
            ASSERT_LE(e.x, 1e6 / (rMin * rMin) * (1 + 1e-12));
        }
    }
}

TEST(DirectLight, SpotConeHasFullInnerZeroOuterAndSmoothEdge) {
    Light spot;
    spot.type = LightType::Spot;
    spot.position = {0, 3, 0};
    spot.direction = {0, -1, 0};
    spot.innerAngle = 20;
    spot.outerAngle = 35;
    const double deg = std::numbers::pi / 180;
    auto factorAt = [&](double angleDeg) {
        return spotFactor(spot, {std::sin(angleDeg * deg), -std::cos(angleDeg * deg), 0});
    };
    EXPECT_EQ(factorAt(0), 1.0);
    EXPECT_EQ(factorAt(19.9), 1.0);
    EXPECT_EQ(factorAt(35.1), 0.0);
    double previous = 1.0;
    for (double a = 20; a <= 35; a += 0.5) {
        const double f = factorAt(a);
        EXPECT_LE(f, previous + 1e-15);
        EXPECT_LE(std::abs(f - previous), 0.06); // no jump
        previous = f;
    }
    Light point = spot;
    point.type = LightType::Point;
    EXPECT_EQ(spotFactor(point, {1, 0, 0}), 1.0);
}

TEST(DirectLight, LinearAndSuperposed) {
    const Level maze = test::smallMaze();
    LevelMesh mesh(maze, 4);
    RayScene scene(mesh);
    const auto both = computeDirectIrradiance(mesh, scene, maze.lights);
    const auto first = computeDirectIrradiance(mesh, scene, {maze.lights[0]});
    const auto second = computeDirectIrradiance(mesh, scene, {maze.lights[1]});
    Light doubled = maze.lights[0];
    doubled.intensity = doubled.intensity * 2.0;
    const auto twice = computeDirectIrradiance(mesh, scene, {doubled});
    for (std::size_t i = 0; i < both.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(both[i][c], first[i][c] + second[i][c], 1e-12 * (1 + both[i][c]));
            ASSERT_NEAR(twice[i][c], 2 * first[i][c], 1e-12 * (1 + twice[i][c]));
        }
}
