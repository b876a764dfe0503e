// Probe lookups (LightProbes::blendAt): exact at probe centres, continuous across a cell
// boundary through an opening, never blending through a wall; a rotated level gives the
// same probes, rotated.
#include "TestLevels.h"

#include "mrt/runtime/LightProbes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <unistd.h>

using namespace mrt;

namespace {

constexpr int kResolution = 4;

ModuleCache& sharedCache() { return test::sharedCache(kResolution); }

/// A level lit by MRT (default settings) with its probes.
struct Lit {
    LevelMesh mesh;
    std::unique_ptr<LightProbes> probes;
};

Lit light(const Level& level, int grid = 3) {
    Lit lit{LevelMesh(level, kResolution), nullptr};
    RayScene scene(lit.mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(lit.mesh, scene, level.lights);
    const MrtSettings mrt;
    const MrtSolver solver(level, lit.mesh, sharedCache(), mrt);
    ProbeSettings ps;
    ps.grid = grid;
    lit.probes = std::make_unique<LightProbes>(level, lit.mesh, sharedCache(), mrt, ps);
    lit.probes->update(solver.relight(direct), direct);
    return lit;
}

/// Dead end, corridor, dead end along +x; lit in the first cell.
Level corridor3() {
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::DeadEnd, 90),
                                      test::cell(1, 0, ModuleType::Corridor, 90),
                                      test::cell(2, 0, ModuleType::DeadEnd, 270)},
                                     0.6);
    level.lights.push_back(test::pointLight({1.5, 2.6, 1.9}, {20, 16, 12}));
    return level;
}

const Vec3 kNormals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

double maxAbs(const Vec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

} // namespace

TEST(ProbeLookup, ProbeCentresReturnTheirProbe) {
    const Lit lit = light(corridor3());
    const LightProbes& p = *lit.probes;
    EXPECT_EQ(p.probeCount(), 3 * 27);
    for (int i = 0; i < p.probeCount(); ++i) {
        const auto blend = p.blendAt(p.probePosition(i));
        ASSERT_TRUE(blend);
        float total = 0;
        int self = -1;
        for (int j = 0; j < blend->count; ++j) {
            total += blend->weights[j];
            if (blend->probes[j] == i)
                self = j;
        }
        EXPECT_NEAR(total, 1.0f, 1e-6f);
        ASSERT_GE(self, 0) << i;
        EXPECT_NEAR(blend->weights[self], 1.0f, 1e-6f) << i;
        EXPECT_EQ(p.probeCell(i), lit.mesh.grid().cellAt(
                                      static_cast<int>(p.probePosition(i).x / 4),
                                      static_cast<int>(p.probePosition(i).z / 4)));
    }
    // Outside every cell there is nothing to blend.
    EXPECT_FALSE(p.blendAt({-0.5, 2, 2}));
    EXPECT_FALSE(p.irradiance({13, 2, 2}, {0, 1, 0}));
}

TEST(ProbeLookup, WalkingThroughAnOpeningIsContinuous) {
    // Walk along the corridor through both openings (x = 4 and x = 8) in 1 cm steps. With
    // trilinear weights a step of d changes the value by at most d / h times the largest
    // difference between probes adjacent along x (h = 4/3 m, the probe spacing), and at each
    // boundary the two sides agree to round-off.
    const Lit lit = light(corridor3());
    const LightProbes& p = *lit.probes;
    for (const Vec3& n : kNormals)
        for (double y : {0.3, 2.0, 3.5})
            for (double z : {0.2, 1.9, 3.9}) {
                double bound = 0;
                for (int i = 0; i < p.probeCount(); ++i) {
                    const Vec3 a = p.probePosition(i), b = a + Vec3{4.0 / 3, 0, 0};
                    if (b.x > 12)
                        continue;
                    bound = std::max(bound, maxAbs(*p.irradiance(a, n) - *p.irradiance(b, n)));
                }
                const double step = 0.01;
                Vec3 previous = *p.irradiance({1, y, z}, n);
                double worst = 0;
                for (double x = 1 + step; x <= 11; x += step) {
                    const Vec3 e = *p.irradiance({x, y, z}, n);
                    worst = std::max(worst, maxAbs(e - previous));
                    previous = e;
                }
                EXPECT_LE(worst, 1.01 * bound * step / (4.0 / 3) + 1e-9);
                for (double boundary : {4.0, 8.0}) {
                    const Vec3 left = *p.irradiance({boundary - 1e-9, y, z}, n);
                    const Vec3 right = *p.irradiance({boundary + 1e-9, y, z}, n);
                    EXPECT_LT(maxAbs(left - right), 1e-6 * (maxAbs(left) + 1e-3))
                        << "x = " << boundary;
                }
            }
}

TEST(ProbeLookup, NoBlendingThroughAWall) {
    // Two closed rooms back to back (x in [0, 8] lit, x in [8, 16] dark): probes of the dark
    // room are exactly zero, so any light there would have leaked through the wall at x = 8.
    Level level = test::closedRoom(0.6);
    level.cells.push_back(test::cell(2, 0, ModuleType::DeadEnd, 90));
    level.cells.push_back(test::cell(3, 0, ModuleType::DeadEnd, 270));
    const Lit lit = light(level);
    const LightProbes& p = *lit.probes;
    for (const Vec3& n : kNormals)
        for (double x : {8.0 + 1e-6, 8.01, 8.3, 8.6, 9.0}) {
            const Vec3 e = *p.irradiance({x, 1.7, 2.2}, n);
            EXPECT_EQ(e, Vec3{}) << "x = " << x;
        }
    // On the lit side the blend uses the lit cell's probes only, clamped: constant in x
    // within half a probe spacing of the wall.
    const Vec3 n{1, 0, 0};
    const Vec3 last = *p.irradiance({8 - 2.0 / 3, 1.7, 2.2}, n);
    EXPECT_GT(mean(last), 0.0);
    for (double x : {7.5, 7.9, 8.0 - 1e-6}) {
        const auto blend = p.blendAt({x, 1.7, 2.2});
        for (int j = 0; j < blend->count; ++j)
            EXPECT_EQ(p.probeCell(blend->probes[j]), 1);
        EXPECT_LT(maxAbs(*p.irradiance({x, 1.7, 2.2}, n) - last), 1e-6 * maxAbs(last));
    }
}

TEST(ProbeLookup, DiagonalCellsCountOnlyThroughAnOpenPath) {
    // An L of three cells (A (0,0) opens east to B and south to C) and a fourth cell D at
    // (1,1) walled off from B and C. Near the point all four share, A blends A, B and C, B
    // reaches C through A, and D blends only itself.
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::Corner, 90),
                                      test::cell(1, 0, ModuleType::DeadEnd, 270),
                                      test::cell(0, 1, ModuleType::DeadEnd, 0),
                                      test::cell(1, 1, ModuleType::DeadEnd, 90)},
                                     0.5);
    level.lights.push_back(test::pointLight({2, 2, 2}, {10, 10, 10}));
    const Lit lit = light(level);
    const LightProbes& p = *lit.probes;
    auto cellsBlended = [&](const Vec3& at) {
        std::set<int> cells;
        const auto blend = p.blendAt(at);
        for (int j = 0; j < blend->count; ++j)
            if (blend->weights[j] > 0)
                cells.insert(p.probeCell(blend->probes[j]));
        return cells;
    };
    EXPECT_EQ(cellsBlended({3.8, 2, 3.8}), (std::set<int>{0, 1, 2}));
    EXPECT_EQ(cellsBlended({4.2, 2, 3.8}), (std::set<int>{0, 1, 2}));
    EXPECT_EQ(cellsBlended({3.8, 2, 4.2}), (std::set<int>{0, 1, 2}));
    EXPECT_EQ(cellsBlended({4.2, 2, 4.2}), (std::set<int>{3}));
}

TEST(ProbeLookup, RotatedLevelGivesRotatedProbes) {
    // Rotate the small maze by 90 degrees about the origin ((x, z) -> (-z, x)): irradiance at
    // the rotated point facing the rotated normal is the same, up to float round-off and
    // the direct light's ray tracing (as for the vertex lighting).
    const Level level = test::smallMaze();
    const Level rotated = test::rotatedQuarterTurn(level);
    const Lit a = light(level), b = light(rotated);
    auto rot = [](const Vec3& v) { return Vec3{-v.z, v.y, v.x}; };
    double worst = 0, largest = 0;
    for (int i = 0; i < a.probes->probeCount(); ++i) {
        const Vec3 at = a.probes->probePosition(i) + Vec3{0.17, -0.21, 0.29};
        for (const Vec3& n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, -1}, Vec3{0.6, 0, 0.8}}) {
            const Vec3 ea = *a.probes->irradiance(at, n);
            const Vec3 eb = *b.probes->irradiance(rot(at), rot(n));
            worst = std::max(worst, maxAbs(ea - eb));
            largest = std::max(largest, maxAbs(ea));
        }
    }
    EXPECT_GT(largest, 0.0);
    EXPECT_LT(worst, 1e-4 * largest);
}
