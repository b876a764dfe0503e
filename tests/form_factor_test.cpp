#include "TestLevels.h"

#include "mrt/transport/FormFactor.h"

#include <gtest/gtest.h>

#include <random>

using namespace mrt;

namespace {

AxisRect rect(int axis, int sign, double plane, double lo0, double hi0, double lo1, double hi1) {
    AxisRect r;
    r.axis = axis;
    r.sign = sign;
    r.plane = plane;
    r.lo[0] = lo0;
    r.hi[0] = hi0;
    r.lo[1] = lo1;
    r.hi[1] = hi1;
    return r;
}

} // namespace

// Textbook values (Howell's catalogue): unit squares facing each other at distance 1 exchange
// F = 0.19982; two unit squares at right angles sharing an edge, F = 0.20004.
TEST(FormFactor, ClosedFormsMatchTextbookValues) {
    const AxisRect floor = rect(1, +1, 0.0, 0, 1, 0, 1);
    const AxisRect ceiling = rect(1, -1, 1.0, 0, 1, 0, 1);
    const AxisRect wall = rect(0, +1, 0.0, 0, 1, 0, 1); // x = 0 plane, y and z in [0, 1]
    EXPECT_NEAR(areaFormFactor(floor, ceiling), 0.19982, 1e-5);
    EXPECT_NEAR(areaFormFactor(floor, wall), 0.20004, 1e-5);
}

TEST(FormFactor, ClosedFormsMatchBruteForceQuadrature) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto span = [&](double& lo, double& hi) {
        lo = u(rng);
        hi = lo + 0.5 + std::abs(u(rng));
    };
    for (int trial = 0; trial < 12; ++trial) {
        double a0, a1, b0, b1, c0, c1, d0, d1;
        span(a0, a1);
        span(b0, b1);
        span(c0, c1);
        span(d0, d1);
        // Parallel, offset in the plane, 0.6 to 1.6 apart.
        const AxisRect a = rect(2, +1, 0.0, a0, a1, b0, b1);
        const AxisRect b = rect(2, -1, 1.1 + 0.5 * u(rng), c0, c1, d0, d1);
        const double exact = areaFormFactor(a, b);
        EXPECT_GT(exact, 0.0);
        EXPECT_NEAR(areaFormFactorMidpoint(a, b, 20), exact, 2e-3 * exact) << "trial " << trial;
        // Perpendicular, apart: a floor patch (y = 0, z in [0, 1]) against a wall patch
        // (z = 1.2 to 1.8, facing -z) above it and offset along x.
        const AxisRect f = rect(1, +1, 0.0, a0, a1, 0.0, 1.0);
        const AxisRect w = rect(2, -1, 1.5 + 0.3 * u(rng), c0, c1, 0.2 + 0.1 * u(rng), 1.4);
        const double exactP = areaFormFactor(f, w);
        EXPECT_GT(exactP, 0.0);
        EXPECT_NEAR(areaFormFactorMidpoint(f, w, 20), exactP, 2e-3 * exactP) << "trial " << trial;
    }
}

TEST(FormFactor, GaussIsAccurateForPairsACellApart) {
    // Patches of 0.5 m four or more metres apart: the far-field rule used between cells.
    const AxisRect a = rect(1, +1, 0.0, 0.0, 0.5, 0.0, 0.5);
    for (double x : {4.0, 6.0, 10.0}) {
        const AxisRect b = rect(0, -1, x, 0.5, 1.0, 1.0, 1.5);
        const double exact = areaFormFactor(a, b);
        EXPECT_NEAR(areaFormFactorGauss(a, b), exact, 2e-3 * exact) << x;
    }
}

TEST(FormFactor, FacingAwayAndCoplanarGiveZero) {
    const AxisRect floor = rect(1, +1, 0.0, 0, 1, 0, 1);
    EXPECT_EQ(areaFormFactor(floor, rect(1, +1, 1.0, 0, 1, 0, 1)), 0.0); // both face up
    EXPECT_EQ(areaFormFactor(floor, rect(1, -1, 0.0, 2, 3, 0, 1)), 0.0); // coplanar
    EXPECT_EQ(areaFormFactor(floor, rect(1, -1, -1.0, 0, 1, 0, 1)), 0.0); // below the floor
    EXPECT_EQ(areaFormFactor(floor, rect(0, -1, 0.0, 0, 1, 0, 1)), 0.0);  // wall facing away
}

TEST(FormFactor, ReciprocityHoldsForEveryPairInAModule) {
    // A_i F_ij = A_j F_ji: the closed forms evaluated in both orders (different code paths
    // for perpendicular pairs) agree to round-off.
    ModuleMesh mesh(ModuleType::Corner, 4, 4.0);
    const auto& v = mesh.vertices();
    double worst = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i)
        for (std::size_t j = i + 1; j < v.size(); ++j) {
            const double gij = areaFormFactor(v[i].patch, v[j].patch);
            const double gji = areaFormFactor(v[j].patch, v[i].patch);
            if (gij > 0)
                worst = std::max(worst, std::abs(gij - gji) / gij);
            else
                EXPECT_EQ(gji, 0.0);
        }
    EXPECT_LT(worst, 1e-9);
}

TEST(FormFactor, ClosedRoomRowsSumToOne) {
    const Level room = test::closedRoom(0.5);
    LevelMesh mesh(room, 6);
    RayScene scene(mesh);
    TransferMatrix transfer(mesh, scene);
    double worst = 0.0;
    for (std::size_t i = 0; i < transfer.size(); ++i)
        worst = std::max(worst, std::abs(transfer.rowSum(i) - 1.0));
    EXPECT_LT(worst, 0.01);  // the bound
    EXPECT_LT(worst, 1e-5);  // what closed forms give (float storage)
    EXPECT_EQ(transfer.stats().rays, 0u); // a 1x2 box is convex: nothing to trace
}

TEST(FormFactor, TransferMatrixIsSymmetricAndRaysOnlyWhereNeeded) {
    LevelMesh mesh(test::smallMaze(), 3);
    RayScene scene(mesh);
    TransferMatrix transfer(mesh, scene);
    const auto& rows = transfer.rowStart();
    const auto& cols = transfer.columns();
    for (std::size_t i = 0; i < transfer.size(); ++i)
        for (auto k = rows[i]; k < rows[i + 1]; ++k) {
            ASSERT_EQ(transfer.entry(cols[k], i), transfer.values()[k]);
            ASSERT_NE(cols[k], i);
        }
    EXPECT_GT(transfer.stats().rays, 0u);
    // Every open side of this maze meets an open side: it is a closed enclosure, so every
    // row sums to exactly 1. Closed forms are exact; the error comes from partial
    // visibility (a 16- or 4-ray fraction per pair), measured at most 0.4 % here.
    for (std::size_t i = 0; i < transfer.size(); ++i)
        EXPECT_NEAR(transfer.rowSum(i), 1.0, 0.01) << "vertex " << i;
}

TEST(FormFactor, AnOpenSideFacingAWallLetsLightEscape) {
    // (0,0) opens east onto (1,0), whose west side is a wall: that wall faces into (1,0) and
    // its back is no lighting surface, so light leaving (0,0) eastwards is lost, exactly as
    // through an open side with no neighbour.
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::DeadEnd, 90),
                                      test::cell(1, 0, ModuleType::DeadEnd, 0)},
                                     0.5);
    LevelMesh mesh(level, 4);
    RayScene scene(mesh);
    TransferMatrix transfer(mesh, scene);
    double sum0 = 0, sum1 = 0;
    for (std::size_t i = 0; i < transfer.size(); ++i) {
        const int cell = mesh.vertices()[i].cell;
        // No light is exchanged between the two cells at all.
        for (auto k = transfer.rowStart()[i]; k < transfer.rowStart()[i + 1]; ++k)
            ASSERT_EQ(mesh.vertices()[transfer.columns()[k]].cell, cell);
        (cell == 0 ? sum0 : sum1) += transfer.rowSum(i) * mesh.vertices()[i].area;
    }
    // Area-weighted mean row sum: the fraction of emitted light that stays in each cell.
    // Each cube has one opening of its six faces, so a good part escapes (not exactly 1/6:
    // the opening sees the rest of the cube at grazing angles).
    EXPECT_LT(sum0 / 80.0, 0.95);
    EXPECT_LT(sum1 / 80.0, 0.95);
    EXPECT_GT(sum0 / 80.0, 0.7);
}
