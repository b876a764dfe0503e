// The modular runtime against the reference on one-module levels: with a full-rank basis
// they agree to float round-off; truncated, the error is exactly the basis's truncation error.
#include "TestLevels.h"

#include "mrt/precompute/InModuleTransfer.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightingError.h"
#include "mrt/runtime/MrtSolver.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

constexpr int kResolution = 5;

std::string tempCacheDir(const char* name) {
    return test::cacheDir(std::string("solver-r5-") + name);
}

PrecomputeSettings settingsWithKMax(int kMax) {
    PrecomputeSettings s;
    s.resolution = kResolution;
    s.basis.kMax = kMax;
    return s;
}

/// Each module on its own (a one-module level has no neighbours anyway), hybrid basis.
MrtSettings alone(int k) {
    MrtSettings s;
    s.k = k;
    s.depth = 0;
    return s;
}

/// Relative area-weighted RMS difference, over the channels.
double relativeError(const LevelMesh& mesh, const std::vector<Vec3>& x,
                     const std::vector<Vec3>& ref) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double a = mesh.vertices()[i].area;
            num += a * (x[i][c] - ref[i][c]) * (x[i][c] - ref[i][c]);
            den += a * ref[i][c] * ref[i][c];
        }
    return std::sqrt(num / den);
}

/// A one-module level: a tee at (2, -1), rotated, coloured walls, one light given in the
/// module frame.
Level oneModule(int rotation, const Vec3& lightInModule) {
    Level level;
    level.cells = {test::cell(2, -1, ModuleType::Tee, rotation)};
    level.materials.wall = {0.8, 0.5, 0.3};
    ModulePlacement placement{2, -1, rotation, level.cellSize};
    level.lights.push_back(
        test::pointLight(placement.worldFromModulePoint(lightInModule), {30, 20, 10}));
    return level;
}

} // namespace

TEST(MrtSolver, FullRankOnAPriorLightMatchesTheReference) {
    const std::string dir = tempCacheDir("full");
    ModuleCache cache(dir, settingsWithKMax(100000));
    // (i + 0.5) / 6 on the interior grid: one of the prior's own lights.
    const double s = 4.0;
    const Vec3 priorLight{s * (0.1 + 0.8 * 1.5 / 6), s * (0.1 + 0.8 * 4.5 / 6),
                          s * (0.1 + 0.8 * 2.5 / 6)};
    for (int rotation : {0, 90, 180}) {
        const Level level = oneModule(rotation, priorLight);
        const test::Solved ref = test::solveLevel(level, kResolution, 1e-12);
        const MrtSolver solver(level, ref.mesh, cache, alone(100000));
        EXPECT_EQ(solver.usedK(), cache.get(moduleVariantOf(level, 0))
                                      ->basis(0, BasisType::Hybrid)
                                      .kMax());
        const std::vector<Vec3> mrt = solver.relight(ref.direct).indirect;
        // Float operators: a few 1e-7 per product, summed over a few hundred terms.
        EXPECT_LT(relativeError(ref.mesh, mrt, ref.solution.indirect), 2e-5)
            << "rotation " << rotation;
    }
}

TEST(MrtSolver, HeldOutLightErrorIsTheBasisTruncationError) {
    const std::string dir = tempCacheDir("k64"); // shared with the next test: same settings
    ModuleCache cache(dir, settingsWithKMax(64));
    const Vec3 heldOut{1.37, 2.91, 0.83}; // not on the prior's grid
    for (int rotation : {0, 270}) {
        const Level level = oneModule(rotation, heldOut);
        const test::Solved ref = test::solveLevel(level, kResolution, 1e-12);
        const MrtSolver solver(level, ref.mesh, cache, alone(8));
        ASSERT_EQ(solver.usedK(), 8);
        const std::vector<Vec3> mrt = solver.relight(ref.direct).indirect;
        const double levelError = relativeError(ref.mesh, mrt, ref.solution.indirect);

        // The same truncation measured on the basis alone, in double, in the module frame.
        const auto module = cache.get(moduleVariantOf(level, 0));
        const ModuleMesh& mesh = ref.mesh.moduleMesh(ModuleType::Tee);
        const InModuleTransfer t = computeInModuleTransfer(mesh, level.materials);
        Light local = level.lights[0];
        local.position = heldOut;
        const Eigen::VectorXd ed = moduleDirectIrradiance(mesh, local);
        double num = 0, den = 0;
        for (int c = 0; c < 3; ++c) {
            const ModuleBasis& b = module->basis(c, BasisType::Hybrid);
            const Eigen::VectorXd e = ed * level.lights[0].intensity[c];
            const Eigen::VectorXd exact = t.transfer[c] * e;
            const Eigen::VectorXd approx = b.indirectFromCoeff.leftCols(8) * (b.projectionForRank(8) * e);
            num += b.area.dot((approx - exact).cwiseAbs2());
            den += b.area.dot(exact.cwiseAbs2());
        }
        const double basisError = std::sqrt(num / den);
        EXPECT_GT(basisError, 1e-3); // k = 8 really truncates
        EXPECT_NEAR(levelError, basisError, 1e-4 * basisError + 1e-5) << "rotation " << rotation;
    }
}

TEST(MrtSolver, ErrorFallsWithKOnAHeldOutLight) {
    const std::string dir = tempCacheDir("k64");
    ModuleCache cache(dir, settingsWithKMax(64));
    const Level level = oneModule(90, {2.63, 1.18, 3.02});
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-12);
    double previous = 1e9;
    for (int k : {1, 2, 4, 8, 16, 32, 64}) {
        const MrtSolver solver(level, ref.mesh, cache, alone(k));
        const LightingError e = compareLighting(ref.mesh, solver.relight(ref.direct).indirect,
                                                ref.solution.indirect);
        EXPECT_LE(e.relRmse, previous * (1 + 1e-4)) << "k " << k;
        previous = e.relRmse;
    }
    EXPECT_LT(previous, 0.01);
}
