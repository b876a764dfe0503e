// Light between modules: MRT against the reference on small levels, per propagation depth,
// and the invariants that have exact answers (sealed rooms stay dark, walls stop light,
// rotation only permutes, the same input gives the same output).
#include "TestLevels.h"

#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightingError.h"
#include "mrt/runtime/MrtSolver.h"

#include <gtest/gtest.h>


using namespace mrt;

namespace {

constexpr int kResolution = 4;

ModuleCache& sharedCache() { return test::sharedCache(kResolution); }

MrtSettings atDepth(int depth, int k = 16) {
    MrtSettings s;
    s.depth = depth;
    s.k = k;
    return s;
}

LightingError mrtError(const Level& level, const test::Solved& ref, const MrtSettings& s,
                       MrtResult* out = nullptr) {
    const MrtSolver solver(level, ref.mesh, sharedCache(), s);
    MrtResult r = solver.relight(ref.direct);
    const LightingError e = compareLighting(ref.mesh, r.indirect, ref.solution.indirect);
    if (out)
        *out = std::move(r);
    return e;
}

/// A straight corridor of `length` cells along +x, closed by dead ends, lit in the first.
Level corridor(int length) {
    Level level = test::uniformLevel({}, 0.5);
    level.cells.push_back(test::cell(0, 0, ModuleType::DeadEnd, 90));
    for (int x = 1; x + 1 < length; ++x)
        level.cells.push_back(test::cell(x, 0, ModuleType::Corridor, 90));
    level.cells.push_back(test::cell(length - 1, 0, ModuleType::DeadEnd, 270));
    level.lights.push_back(test::pointLight({1.5, 2.6, 1.9}, {20, 20, 20}));
    return level;
}

double cellIndirect(const LevelMesh& mesh, const std::vector<Vec3>& values, int cell) {
    double sum = 0;
    for (int i = 0; i < mesh.cellVertexCount(cell); ++i)
        sum += mean(values[mesh.cellFirstVertex(cell) + i]);
    return sum;
}

} // namespace

TEST(MrtPropagation, ClosedRoomOfTwoDeadEndsMatchesTheReference) {
    const Level level = test::closedRoom(0.5);
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-10);
    MrtResult result;
    const LightingError alone = mrtError(level, ref, atDepth(0));
    const LightingError joined = mrtError(level, ref, atDepth(1, 64), &result);
    // Alone, the unlit half gets nothing but its own bounces: far off. Joined, what is left
    // is the interface discretization (4x4 positions x 4x4 directions, 32 basis vectors).
    EXPECT_GT(alone.relRmse, 0.3);
    EXPECT_LT(joined.relRmse, 0.03);
    EXPECT_LT(std::abs(joined.meanBias), 0.01);
    EXPECT_TRUE(result.converged);
    EXPECT_GT(result.iterations, 2);
}

TEST(MrtPropagation, CorridorErrorFallsWithDepth) {
    // Light from the first cell reaches the far end only by crossing empty cells. Without
    // carry each depth lets it cross one more, and the error falls with depth.
    const Level level = corridor(6);
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-10);
    double previous = 1e9;
    std::printf("corridor of 6, no carry, rel_rmse / mean_bias by depth:");
    for (int depth = 0; depth <= 4; ++depth) {
        MrtSettings s = atDepth(depth);
        s.carry = false;
        const LightingError e = mrtError(level, ref, s);
        std::printf("  %d: %.4f / %+.4f", depth, e.relRmse, e.meanBias);
        if (depth <= 3) {
            EXPECT_LT(e.relRmse, previous) << "depth " << depth;
        }
        previous = e.relRmse;
        if (depth >= 2) {
            EXPECT_LT(e.relRmse, 0.08) << "depth " << depth;
            EXPECT_LT(std::abs(e.meanBias), 0.05) << "depth " << depth;
        }
    }
    std::printf("\n");
}

TEST(MrtPropagation, CarryMakesEveryDepthReachTheFarEnd) {
    // With carry (the default), light that is still travelling when a link ends goes on in
    // the next iteration: every depth from 1 up converges to the same answer (to the bounce
    // tolerance), as good as the deepest truncated one, with no energy lost.
    const Level level = corridor(6);
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-10);
    MrtSettings truncated = atDepth(4);
    truncated.carry = false;
    const LightingError deepest = mrtError(level, ref, truncated);
    std::printf("corridor of 6, carry, rel_rmse / mean_bias by depth:");
    std::vector<LightingError> errors;
    for (int depth = 1; depth <= 4; ++depth) {
        MrtSettings s = atDepth(depth);
        s.tolerance = 1e-5;
        errors.push_back(mrtError(level, ref, s));
        std::printf("  %d: %.5f / %+.5f", depth, errors.back().relRmse, errors.back().meanBias);
    }
    std::printf("  (truncated at 4: %.5f)\n", deepest.relRmse);
    for (const LightingError& e : errors) {
        EXPECT_NEAR(e.relRmse, errors.back().relRmse, 1e-3);
        EXPECT_LE(e.relRmse, deepest.relRmse + 1e-3);
        EXPECT_LT(std::abs(e.meanBias), 0.01);
    }
}

TEST(MrtPropagation, SmallMazeAtDefaultDepth) {
    const Level level = test::smallMaze();
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-10);
    const LightingError e = mrtError(level, ref, atDepth(2));
    std::printf("small maze depth 2: rel_rmse %.4f, rel_max %.4f, mean_bias %+.4f\n", e.relRmse,
                e.relMax, e.meanBias);
    EXPECT_LT(e.relRmse, 0.10);
    EXPECT_LT(std::abs(e.meanBias), 0.06);
}

TEST(MrtPropagation, SealedRoomsStayExactlyDark) {
    // Two closed rooms side by side (back-to-back walls between them), light in the first:
    // at any depth the second receives exactly nothing.
    Level level = test::closedRoom(0.8);
    level.cells.push_back(test::cell(2, 0, ModuleType::DeadEnd, 90));
    level.cells.push_back(test::cell(3, 0, ModuleType::DeadEnd, 270));
    const LevelMesh mesh(level, kResolution);
    RayScene scene(mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    const MrtSolver solver(level, mesh, sharedCache(), atDepth(4));
    const MrtResult r = solver.relight(direct);
    EXPECT_GT(cellIndirect(mesh, r.indirect, 1), 0.0);
    for (int cell : {2, 3})
        for (int i = 0; i < mesh.cellVertexCount(cell); ++i)
            EXPECT_EQ(r.indirect[mesh.cellFirstVertex(cell) + i], Vec3{}) << "cell " << cell;
}

TEST(MrtPropagation, AnOpeningOntoAWallLetsLightEscape) {
    // A dead end opening east onto the west wall of a corridor running north-south: the
    // light leaves through the opening and is lost; the corridor stays dark.
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::DeadEnd, 90),
                                      test::cell(1, 0, ModuleType::Corridor, 0)},
                                     0.6);
    level.lights.push_back(test::pointLight({1.5, 2.5, 2.0}, {20, 20, 20}));
    const LevelMesh mesh(level, kResolution);
    RayScene scene(mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    const MrtSolver solver(level, mesh, sharedCache(), atDepth(2));
    EXPECT_EQ(solver.neighbourLinks(), 0);
    const MrtResult r = solver.relight(direct);
    EXPECT_EQ(cellIndirect(mesh, r.indirect, 1), 0.0);
}

TEST(MrtPropagation, RotatingTheLevelOnlyPermutes) {
    // Rotate the small maze by 90 degrees about the origin: cell (x, z) -> (-z, x), every
    // module turns by 90, lights move with it. Local vertex i of each cell must relight the
    // same, up to float round-off and the direct light's ray tracing.
    const Level level = test::smallMaze();
    Level rotated = level;
    for (Cell& c : rotated.cells) {
        const int x = c.x;
        c.x = -c.z - 1;
        c.z = x;
        c.rotation = (c.rotation + 90) % 360;
    }
    for (Light& l : rotated.lights)
        l.position = {-l.position.z, l.position.y, l.position.x};
    auto relight = [](const Level& lv) {
        const LevelMesh mesh(lv, kResolution);
        RayScene scene(mesh);
        const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, lv.lights);
        return MrtSolver(lv, mesh, sharedCache(), atDepth(2)).relight(direct).indirect;
    };
    const std::vector<Vec3> a = relight(level), b = relight(rotated);
    ASSERT_EQ(a.size(), b.size());
    double maxValue = 0, maxDiff = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            maxValue = std::max(maxValue, std::abs(a[i][c]));
            maxDiff = std::max(maxDiff, std::abs(a[i][c] - b[i][c]));
        }
    EXPECT_LT(maxDiff, 1e-4 * maxValue);
}

TEST(MrtPropagation, SameInputSameOutputBitForBit) {
    const Level level = test::smallMaze();
    const LevelMesh mesh(level, kResolution);
    RayScene scene(mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    const MrtSolver solver(level, mesh, sharedCache(), atDepth(2));
    const MrtResult a = solver.relight(direct), b = solver.relight(direct);
    EXPECT_EQ(a.iterations, b.iterations);
    for (std::size_t i = 0; i < a.indirect.size(); ++i)
        ASSERT_EQ(a.indirect[i], b.indirect[i]) << i;
}
