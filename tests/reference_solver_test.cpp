#include "TestLevels.h"

#include "mrt/transport/LitMesh.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

using namespace mrt;

namespace {

double powerRatio(const test::Solved& s) {
    const LightingPower p = lightingPower(s.mesh, s.direct, s.solution.indirect);
    return p.indirect / p.direct;
}

} // namespace

// Closed enclosure, uniform albedo: every watt reflected is caught again, so the indirect
// power is the geometric series rho + rho^2 + ... = rho / (1 - rho) times the direct power.
TEST(ReferenceSolver, ClosedRoomEnergyBalance) {
    for (auto [rho, bound] : {std::pair{0.5, 0.01}, std::pair{0.9, 0.02}, std::pair{0.95, 0.02}}) {
        const test::Solved s = test::solveLevel(test::closedRoom(rho), 6, 1e-6);
        const double expected = rho / (1 - rho);
        EXPECT_NEAR(powerRatio(s), expected, bound * expected) << "rho " << rho;
        // What the exact form factors actually give: far inside the bound.
        EXPECT_NEAR(powerRatio(s), expected, 1e-4 * expected) << "rho " << rho;
        for (const auto& c : s.solution.channels)
            EXPECT_TRUE(c.converged);
    }
}

TEST(ReferenceSolver, MatchesADenseDirectSolve) {
    Level room = test::closedRoom(0.8);
    room.materials.wall = {0.8, 0.4, 0.1};
    const test::Solved s = test::solveLevel(room, 4, 1e-10);
    RayScene scene(s.mesh);
    TransferMatrix transfer(s.mesh, scene);
    const int n = static_cast<int>(transfer.size());
    Eigen::MatrixXd F(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            F(i, j) = transfer.entry(i, j) / transfer.areas()[i];
    for (int c = 0; c < 3; ++c) {
        Eigen::VectorXd rho(n), ed(n);
        for (int i = 0; i < n; ++i) {
            rho(i) = s.mesh.vertices()[i].albedo[c];
            ed(i) = s.direct[i][c];
        }
        // b = rho (e_d + F b)  =>  (I - diag(rho) F) b = rho e_d;  e_ind = F b.
        const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n) - rho.asDiagonal() * F;
        const Eigen::VectorXd b = M.partialPivLu().solve(rho.cwiseProduct(ed));
        const Eigen::VectorXd eind = F * b;
        for (int i = 0; i < n; ++i)
            ASSERT_NEAR(s.solution.indirect[i][c], eind(i), 1e-7 * (1 + eind(i))) << i;
    }
}

TEST(ReferenceSolver, RotatedLevelRelightsIdentically) {
    const Level level = test::smallMaze();
    // Rotate the whole level by 90 degrees clockwise seen from above: (x, z) -> (-z, x).
    Level rotated = level;
    for (Cell& c : rotated.cells) {
        const int x = c.x, z = c.z;
        c.x = -z - 1;
        c.z = x;
        c.rotation = (c.rotation + 90) % 360;
    }
    for (Light& l : rotated.lights)
        l.position = {-l.position.z, l.position.y, l.position.x};

    const test::Solved a = test::solveLevel(level, 6);
    const test::Solved b = test::solveLevel(rotated, 6);
    ASSERT_EQ(a.mesh.vertices().size(), b.mesh.vertices().size());

    // Match vertices by cell, rotated position and normal (floor vertices of neighbouring
    // cells coincide on shared edges, so the cell is part of the key).
    using Key = std::tuple<int, long, long, long, int, int, int>;
    auto key = [](int cell, const Vec3& p, const Vec3& n) {
        return Key{cell, std::lround(p.x * 600), std::lround(p.y * 600), std::lround(p.z * 600),
                   static_cast<int>(std::lround(n.x)), static_cast<int>(std::lround(n.y)),
                   static_cast<int>(std::lround(n.z))};
    };
    std::map<Key, std::size_t> index;
    for (std::size_t j = 0; j < b.mesh.vertices().size(); ++j) {
        const LevelVertex& v = b.mesh.vertices()[j];
        index[key(v.cell, v.position, v.normal)] = j;
    }
    ASSERT_EQ(index.size(), b.mesh.vertices().size());

    double meanIndirect = 0;
    for (const Vec3& e : a.solution.indirect)
        meanIndirect += mean(e) / a.solution.indirect.size();
    double worst = 0;
    for (std::size_t i = 0; i < a.mesh.vertices().size(); ++i) {
        const LevelVertex& v = a.mesh.vertices()[i];
        const Vec3 p{-v.position.z, v.position.y, v.position.x};
        const Vec3 n{-v.normal.z, v.normal.y, v.normal.x};
        auto it = index.find(key(v.cell, p, n)); // cells keep their order
        ASSERT_NE(it, index.end()) << "vertex " << i << " has no rotated twin";
        const std::size_t j = it->second;
        for (int c = 0; c < 3; ++c) {
            const double floor = 1e-3 * meanIndirect;
            ASSERT_NEAR(a.direct[i][c], b.direct[j][c], 1e-4 * std::max(a.direct[i][c], floor))
                << "vertex " << i << " at " << v.position.x << " " << v.position.y << " "
                << v.position.z << " normal " << v.normal.x << " " << v.normal.y << " "
                << v.normal.z;
            const double ei = a.solution.indirect[i][c], ej = b.solution.indirect[j][c];
            worst = std::max(worst, std::abs(ei - ej) / std::max(ei, floor));
        }
    }
    EXPECT_LE(worst, 1e-4);
}

TEST(ReferenceSolver, LinearAndSuperposed) {
    const Level maze = test::smallMaze();
    Level first = maze, second = maze, scaled = maze;
    first.lights = {maze.lights[0]};
    second.lights = {maze.lights[1]};
    scaled.lights = {maze.lights[0]};
    scaled.lights[0].intensity = scaled.lights[0].intensity * 3.0;
    const auto both = test::solveLevel(maze, 4, 1e-10);
    const auto a = test::solveLevel(first, 4, 1e-10);
    const auto b = test::solveLevel(second, 4, 1e-10);
    const auto s = test::solveLevel(scaled, 4, 1e-10);
    for (std::size_t i = 0; i < both.solution.indirect.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double sum = a.solution.indirect[i][c] + b.solution.indirect[i][c];
            ASSERT_NEAR(both.solution.indirect[i][c], sum, 1e-6 * (sum + 1e-3));
            ASSERT_NEAR(s.solution.indirect[i][c], 3 * a.solution.indirect[i][c],
                        1e-6 * (3 * a.solution.indirect[i][c] + 1e-3));
        }
}

TEST(ReferenceSolver, SealedRegionGetsExactlyZero) {
    // Two closed rooms side by side (z = 0 and z = 1), light only in the first.
    Level level = test::closedRoom(0.7);
    level.cells.push_back(test::cell(0, 1, ModuleType::DeadEnd, 90));
    level.cells.push_back(test::cell(1, 1, ModuleType::DeadEnd, 270));
    const test::Solved s = test::solveLevel(level, 4);
    for (std::size_t i = 0; i < s.mesh.vertices().size(); ++i)
        if (s.mesh.vertices()[i].cell >= 2) {
            ASSERT_EQ(s.direct[i], Vec3{});
            ASSERT_EQ(s.solution.indirect[i], Vec3{}) << "light leaked into vertex " << i;
        }
}

TEST(ReferenceSolver, DeterministicBitForBit) {
    const auto a = test::solveLevel(test::smallMaze(), 4, 1e-6);
    const auto b = test::solveLevel(test::smallMaze(), 4, 1e-6);
    for (std::size_t i = 0; i < a.solution.indirect.size(); ++i)
        ASSERT_EQ(a.solution.indirect[i], b.solution.indirect[i]);
}

TEST(ReferenceSolver, BlackSurfacesReflectNothingButStillReceive) {
    Level room = test::closedRoom(0.5);
    room.materials.floor = {0, 0, 0};
    const test::Solved s = test::solveLevel(room, 4);
    double floorIndirect = 0;
    for (std::size_t i = 0; i < s.mesh.vertices().size(); ++i) {
        ASSERT_TRUE(std::isfinite(s.solution.indirect[i].x));
        if (s.mesh.vertices()[i].group == SurfaceGroup::Floor)
            floorIndirect += s.solution.indirect[i].x;
    }
    EXPECT_GT(floorIndirect, 0.0);
    // Less than the closed-room bound with the brightest albedo.
    EXPECT_LT(powerRatio(s), 0.5 / (1 - 0.5));
}
