// MrtSolver::update against relight: exact where nothing is approximated (no change; depth 0,
// where cells exchange nothing), the whole relight when the change reaches too far.
#include "TestLevels.h"

#include "mrt/runtime/MrtSolver.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"

#include <gtest/gtest.h>

#include <cstdio>

using namespace mrt;

namespace {

constexpr int kResolution = 4;

/// The small maze, its direct light, and a change that keeps every cell.
struct Scene {
    Level level = test::smallMaze();
    LevelMesh mesh{level, kResolution};
    RayScene rays{mesh};
    std::vector<Vec3> direct = computeDirectIrradiance(mesh, rays, level.lights);
    /// The direct light with one cell's twice as bright.
    std::vector<Vec3> brighterIn(int cell) const {
        std::vector<Vec3> out = direct;
        for (int i = 0; i < mesh.cellVertexCount(cell); ++i) {
            Vec3& v = out[static_cast<std::size_t>(mesh.cellFirstVertex(cell) + i)];
            v = v * 2.0;
        }
        return out;
    }
    MrtSolver::Change unchanged() const {
        MrtSolver::Change c;
        for (int i = 0; i < mesh.cellCount(); ++i)
            c.previousOf.push_back(i);
        c.directChanged.assign(static_cast<std::size_t>(mesh.cellCount()), 0);
        return c;
    }
};

} // namespace

TEST(MrtUpdate, NothingChangedWritesNothing) {
    Scene s;
    const MrtSolver solver(s.level, s.mesh, test::sharedCache(kResolution), MrtSettings{});
    MrtSolver::WarmState state;
    const MrtResult first = solver.relight(s.direct, false, false, nullptr, {}, &state);
    EXPECT_EQ(state.channels, 3);
    const MrtResult again =
        solver.update(s.direct, false, false, nullptr, s.unchanged(), first.indirect, state);
    EXPECT_EQ(again.cellsUpdated, 0);
    EXPECT_EQ(again.iterations, 0);
    EXPECT_FALSE(again.fellBack);
    EXPECT_EQ(again.indirect, first.indirect); // bit for bit: nothing was written
}

namespace {

/// At depth 0, cell 2's direct light doubled: the update from the last answer's state, and
/// the whole relight of the brighter light, with `settings` (depth set to 0).
std::pair<MrtResult, MrtResult> updateOneCellAlone(MrtSettings settings) {
    Scene s;
    settings.depth = 0;
    const MrtSolver solver(s.level, s.mesh, test::sharedCache(kResolution), settings);
    MrtSolver::WarmState state;
    const MrtResult before = solver.relight(s.direct, false, false, nullptr, {}, &state);
    const int cell = 2;
    const std::vector<Vec3> brighter = s.brighterIn(cell);
    MrtSolver::Change change = s.unchanged();
    change.directChanged[cell] = 1;
    MrtResult updated =
        solver.update(brighter, false, false, nullptr, change, before.indirect, state);
    return {std::move(updated), solver.relight(brighter, false, false)};
}

} // namespace

TEST(MrtUpdate, AtDepthZeroOnlyTheChangedCellIsWrittenAndItIsExact) {
    // Without exchange a cell's light is its own: updating one cell is the whole answer.
    const auto [updated, whole] = updateOneCellAlone(MrtSettings{});
    EXPECT_EQ(updated.cellsUpdated, 1);
    EXPECT_EQ(updated.updatedCells, std::vector<int>{2});
    EXPECT_LE(test::maxRelativeDifference(updated.indirect, whole.indirect), 1e-6);
}

TEST(MrtUpdate, BFloat16UpdateMultipliesAsTheRelightDoes) {
    // So with a per-vertex product in bfloat16 the update must multiply as the relight does:
    // the float products of the update's old path (Eigen's, for the projection) differed from
    // it by the rounding, about 1e-3.
    for (Precision MrtSettings::*product : {&MrtSettings::reconstruct, &MrtSettings::project}) {
        MrtSettings settings;
        settings.*product = Precision::BFloat16;
        const auto [updated, whole] = updateOneCellAlone(settings);
        EXPECT_EQ(updated.updatedCells, std::vector<int>{2});
        EXPECT_LE(test::maxRelativeDifference(updated.indirect, whole.indirect), 1e-6)
            << (product == &MrtSettings::project ? "project" : "reconstruct");
    }
}

TEST(MrtUpdate, BeyondItsBudgetItRelightsTheWholeLevel) {
    Scene s;
    MrtSettings settings;
    settings.updatePasses = 0.5; // fewer updates than one pass over the level
    const MrtSolver solver(s.level, s.mesh, test::sharedCache(kResolution), settings);
    MrtSolver::WarmState state;
    const MrtResult before = solver.relight(s.direct, false, false, nullptr, {}, &state);
    std::vector<Vec3> brighter = s.direct;
    for (Vec3& v : brighter)
        v = v * 3.0;
    MrtSolver::Change change = s.unchanged();
    change.directChanged.assign(change.directChanged.size(), 1); // every cell
    const MrtResult updated =
        solver.update(brighter, false, false, nullptr, change, before.indirect, state);
    EXPECT_TRUE(updated.fellBack);
    const MrtResult whole = solver.relight(brighter, false, false);
    EXPECT_LE(test::maxRelativeDifference(updated.indirect, whole.indirect), 1e-6);
    // The state it leaves is the whole relight's: a further update with nothing changed
    // writes nothing and keeps that answer.
    const MrtResult again =
        solver.update(brighter, false, false, nullptr, s.unchanged(), updated.indirect, state);
    EXPECT_EQ(again.cellsUpdated, 0);
    EXPECT_EQ(again.indirect, updated.indirect);
}

TEST(MrtUpdate, ADirectChangeUpdatedCellByCellStaysWithinTheBounceTolerance) {
    // Brighten one cell's direct light: the update reaches further than that cell (light
    // crosses modules) and ends within the bounce tolerance of the whole relight. Six cells
    // are all within reach: the budget is raised so that the update runs to its end.
    Scene s;
    MrtSettings settings;
    settings.updatePasses = 100;
    const MrtSolver solver(s.level, s.mesh, test::sharedCache(kResolution), settings);
    MrtSolver::WarmState state;
    const MrtResult before = solver.relight(s.direct, false, false, nullptr, {}, &state);
    const int cell = 0;
    const std::vector<Vec3> brighter = s.brighterIn(cell);
    MrtSolver::Change change = s.unchanged();
    change.directChanged[cell] = 1;
    const MrtResult updated =
        solver.update(brighter, false, false, nullptr, change, before.indirect, state);
    EXPECT_FALSE(updated.fellBack);
    EXPECT_GT(updated.cellsUpdated, 1);
    EXPECT_GT(updated.iterations, 1);
    MrtSettings tight = settings;
    tight.tolerance = 1e-7;
    const MrtSolver converged(s.level, s.mesh, test::sharedCache(kResolution), tight);
    const MrtResult exact = converged.relight(brighter, false, false);
    const MrtResult whole = solver.relight(brighter, false, false);
    std::printf("max relative difference from the converged answer: whole loop %.2e, update "
                "%.2e (%d cells, %d updates, %d rounds)\n",
                test::maxRelativeDifference(whole.indirect, exact.indirect),
                test::maxRelativeDifference(updated.indirect, exact.indirect), updated.cellsUpdated,
                updated.cellUpdates, updated.iterations);
    // No worse than the whole loop stopped at its tolerance, plus the update's residual.
    EXPECT_LE(test::maxRelativeDifference(updated.indirect, exact.indirect),
              test::maxRelativeDifference(whole.indirect, exact.indirect) + 1e-4);
}
