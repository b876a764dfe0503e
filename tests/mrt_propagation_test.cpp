// Light between modules: MRT against the reference on small levels, per propagation depth,
// and the invariants that have exact answers (sealed rooms stay dark, walls stop light,
// rotation only permutes, the same input gives the same output).
#include "TestLevels.h"

#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightingError.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <gtest/gtest.h>

#include <array>
#include <thread>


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

/// levels/maze8.json at kResolution with its direct light, built once for the tests that
/// relight it several ways.
struct LitLevel {
    Level level;
    std::unique_ptr<LevelMesh> mesh;
    std::vector<Vec3> direct;
};
const LitLevel& maze8() {
    static const LitLevel lit = [] {
        auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/maze8.json");
        MRT_CHECK(level, "%s", level ? "" : level.error().c_str());
        LitLevel out{*level, std::make_unique<LevelMesh>(*level, kResolution), {}};
        RayScene scene(*out.mesh);
        out.direct = computeDirectIrradiance(*out.mesh, scene, out.level.lights);
        return out;
    }();
    return lit;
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
    // Measured 0.019 and -0.001 (carry on, 6 direction bins); the bounds leave room for the
    // sampling of the precompute, not for a regression back to 0.04 without carry.
    EXPECT_LT(e.relRmse, 0.03);
    EXPECT_LT(std::abs(e.meanBias), 0.01);
}

TEST(MrtPropagation, ClosedRoomAndRingKeepTheEnergyBalance) {
    // In a closed enclosure of uniform albedo every watt of direct light comes back as
    // rho / (1 - rho) watts of indirect light. The 2x2 ring of corners is the closed loop
    // (levels/ring.json); measured within 0.03 % for both (1e-3 bounce tolerance).
    Level ring = test::uniformLevel({test::cell(0, 0, ModuleType::Corner, 90),
                                     test::cell(1, 0, ModuleType::Corner, 180),
                                     test::cell(1, 1, ModuleType::Corner, 270),
                                     test::cell(0, 1, ModuleType::Corner, 0)},
                                    0.6);
    ring.lights.push_back(test::pointLight({1.7, 2.6, 1.6}, {20, 20, 20}));
    for (const Level& level : {test::closedRoom(0.6), ring}) {
        const LevelMesh mesh(level, kResolution);
        RayScene scene(mesh);
        const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
        const MrtResult r = MrtSolver(level, mesh, sharedCache(), atDepth(2)).relight(direct);
        double pd = 0, pi = 0;
        for (std::size_t i = 0; i < direct.size(); ++i) {
            pd += mesh.vertices()[i].area * mean(direct[i]);
            pi += mesh.vertices()[i].area * mean(r.indirect[i]);
        }
        std::printf("%zu cells: indirect / direct %.5f (exact %.5f)\n", level.cells.size(),
                    pi / pd, 0.6 / 0.4);
        EXPECT_NEAR(pi / pd, 0.6 / 0.4, 0.01 * 0.6 / 0.4) << level.cells.size() << " cells";
    }
}

TEST(MrtPropagation, SampleLevelsAtDefaultSettings) {
    // The shipped levels small enough for a unit test (the 8x8 to 32x32 mazes are measured by
    // `mrt bench`), at resolution 4: MRT against the reference. Measured 0.014 to 0.036.
    for (const char* name : {"default", "closed_room", "ring", "teaser", "cedec_scale"}) {
        Result<Level> level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/" + name + ".json");
        ASSERT_TRUE(level) << level.error();
        const test::Solved ref = test::solveLevel(*level, kResolution, 1e-6);
        const LightingError e = mrtError(*level, ref, MrtSettings{});
        std::printf("%s: rel_rmse %.4f, mean_bias %+.4f\n", name, e.relRmse, e.meanBias);
        EXPECT_LT(e.relRmse, 0.06) << name;
        EXPECT_LT(std::abs(e.meanBias), 0.02) << name;
    }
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
        for (int i = 0; i < mesh.cellVertexCount(cell); ++i) {
            EXPECT_EQ(direct[mesh.cellFirstVertex(cell) + i], Vec3{}) << "cell " << cell;
            EXPECT_EQ(r.indirect[mesh.cellFirstVertex(cell) + i], Vec3{}) << "cell " << cell;
        }
}

TEST(MrtPropagation, SuperpositionHoldsWithPropagation) {
    // MRT is linear in the direct light, bounce loop and carry included: the two lights of
    // the small maze relit together give the sum of each alone, and scaling a light scales
    // its result. The loop stops at a relative change of 1e-7, so the results agree to ~1e-6.
    const Level level = test::smallMaze();
    const LevelMesh mesh(level, kResolution);
    RayScene scene(mesh);
    const std::vector<Vec3> both = computeDirectIrradiance(mesh, scene, level.lights);
    const std::vector<Vec3> first = computeDirectIrradiance(mesh, scene, {level.lights[0]});
    const std::vector<Vec3> second = computeDirectIrradiance(mesh, scene, {level.lights[1]});
    std::vector<Vec3> scaled = first;
    for (Vec3& v : scaled)
        v = v * 3.5;
    for (int depth : {1, 2, 4}) {
        MrtSettings s = atDepth(depth);
        s.tolerance = 1e-7;
        const MrtSolver solver(level, mesh, sharedCache(), s);
        const MrtResult rBoth = solver.relight(both), r1 = solver.relight(first),
                        r2 = solver.relight(second), rScaled = solver.relight(scaled);
        double maxValue = 0, sumDiff = 0, scaleDiff = 0;
        for (std::size_t i = 0; i < both.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                maxValue = std::max(maxValue, std::abs(rBoth.indirect[i][c]));
                sumDiff = std::max(sumDiff, std::abs(rBoth.indirect[i][c] - r1.indirect[i][c] -
                                                     r2.indirect[i][c]));
                scaleDiff =
                    std::max(scaleDiff, std::abs(rScaled.indirect[i][c] - 3.5 * r1.indirect[i][c]));
            }
        EXPECT_GT(rBoth.iterations, 3) << "depth " << depth;
        EXPECT_LT(sumDiff, 1e-5 * maxValue) << "depth " << depth;
        EXPECT_LT(scaleDiff, 1e-5 * 3.5 * maxValue) << "depth " << depth;
    }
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
    const Level rotated = test::rotatedQuarterTurn(level);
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

TEST(MrtPropagation, SameAnswerBitForBitOnAnyNumberOfThreads) {
    // From 64 cells the solver slices the level into one part per worker thread, so the
    // slices follow the thread count; every product and every convergence sum must not.
    const LitLevel& lit = maze8();
    const Level* level = &lit.level;
    ASSERT_GE(level->cells.size(), 64u);
    const LevelMesh& mesh = *lit.mesh;
    const std::vector<Vec3>& direct = lit.direct;
    auto relightOn = [&](int threads) {
        setWorkerThreadCount(threads);
        const MrtSolver solver(*level, mesh, sharedCache(), atDepth(2));
        MrtResult r = solver.relight(direct);
        setWorkerThreadCount(0);
        return r;
    };
    const MrtResult one = relightOn(1);
    for (int threads : {2, 3, 5}) {
        const MrtResult many = relightOn(threads);
        EXPECT_EQ(many.iterations, one.iterations) << threads << " threads";
        ASSERT_EQ(many.indirect.size(), one.indirect.size());
        for (std::size_t i = 0; i < one.indirect.size(); ++i)
            ASSERT_EQ(many.indirect[i], one.indirect[i]) << "vertex " << i << ", " << threads
                                                         << " threads";
    }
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

TEST(MrtPropagation, AReusedSolverAnswersAsAFreshOne) {
    // A solver keeps its matrices from one relight to the next, and takes back the state it
    // handed to `keep`: whatever the last relight left there (other lights, other lit
    // cells, one channel) must not reach the next answer, nor the state it keeps. Run on
    // maze8, where the stages and the bounce loop are threaded, and from two threads at once
    // (one of them then relights with matrices of its own).
    const LitLevel& lit = maze8();
    const LevelMesh& mesh = *lit.mesh;
    // The other light: a third of the level dark, the rest dimmer and redder.
    std::vector<Vec3> other = lit.direct;
    std::vector<std::uint8_t> otherLit(lit.level.cells.size(), 1);
    for (int cell = 0; cell < static_cast<int>(lit.level.cells.size()); ++cell)
        for (int i = 0; i < mesh.cellVertexCount(cell); ++i) {
            Vec3& d = other[static_cast<std::size_t>(mesh.cellFirstVertex(cell) + i)];
            d = cell % 3 == 0 ? Vec3{} : Vec3{d.x * 0.7, d.y * 0.2, d.z * 0.1};
            otherLit[static_cast<std::size_t>(cell)] = cell % 3 != 0;
        }
    const MrtSolver fresh(lit.level, mesh, sharedCache(), atDepth(2));
    MrtSolver::WarmState expectedState;
    const MrtResult expected = fresh.relight(lit.direct, false, true, nullptr, {}, &expectedState);

    auto expectSame = [&](const MrtResult& r, const MrtSolver::WarmState& state) {
        EXPECT_EQ(r.iterations, expected.iterations);
        ASSERT_EQ(r.indirect.size(), expected.indirect.size());
        for (std::size_t i = 0; i < r.indirect.size(); ++i)
            ASSERT_EQ(r.indirect[i], expected.indirect[i]) << "vertex " << i;
        ASSERT_EQ(r.coefficients.size(), expected.coefficients.size());
        for (std::size_t i = 0; i < r.coefficients.size(); ++i) {
            ASSERT_EQ(r.coefficients[i], expected.coefficients[i]) << i;
            ASSERT_EQ(r.directCoefficients[i], expected.directCoefficients[i]) << i;
        }
        for (std::size_t i = 0; i < r.incomingFields.size(); ++i)
            ASSERT_EQ(r.incomingFields[i], expected.incomingFields[i]) << i;
        ASSERT_EQ(state.x.size(), expectedState.x.size());
        for (std::size_t g = 0; g < state.x.size(); ++g) {
            const auto m = static_cast<Eigen::Index>(3 * expectedState.groupCells[g]);
            // Only the columns the relight wrote are read (all three channels here).
            EXPECT_EQ(state.x[g].leftCols(m), expectedState.x[g].leftCols(m)) << g;
            EXPECT_EQ(state.y0[g].leftCols(m), expectedState.y0[g].leftCols(m)) << g;
            EXPECT_EQ(state.sent[g].leftCols(m), expectedState.sent[g].leftCols(m)) << g;
            EXPECT_EQ(state.notified[g].leftCols(m), expectedState.notified[g].leftCols(m)) << g;
        }
        EXPECT_EQ(state.sentNorm2, expectedState.sentNorm2);
    };

    const MrtSolver reused(lit.level, mesh, sharedCache(), atDepth(2));
    MrtSolver::WarmState state;
    reused.relight(other, false, true, &otherLit, {}, &state);
    reused.relight(other, false, false, &otherLit);
    const MrtResult again = reused.relight(lit.direct, false, true, nullptr, {}, &state);
    expectSame(again, state);

    std::array<MrtResult, 2> concurrent;
    std::array<MrtSolver::WarmState, 2> states;
    std::array<std::thread, 2> threads;
    for (int t = 0; t < 2; ++t)
        threads[t] = std::thread([&, t] {
            for (int round = 0; round < 3; ++round) {
                reused.relight(other, false, true, &otherLit, {}, &states[t]);
                concurrent[t] = reused.relight(lit.direct, false, true, nullptr, {}, &states[t]);
            }
        });
    for (std::thread& t : threads)
        t.join();
    for (int t = 0; t < 2; ++t)
        expectSame(concurrent[t], states[t]);
}

TEST(MrtPropagation, TheTailBringsAnEarlyStopCloserToTheConvergedAnswer) {
    // Stopping the bounce loop early leaves the bounces it did not run; the tail estimates
    // them from the last iteration's gain. Against the loop run to 1e-7, at resolution 4 on
    // maze8 the tail is measured 5.2x closer at tolerance 1e-2 and 11x at 1e-3 (5 and 8
    // iterations; the mean bias, the light still missing, falls more); asserted: 3x closer,
    // and the iterations are the loop's own either way.
    const LitLevel& lit = maze8();
    const Level* level = &lit.level;
    const LevelMesh& mesh = *lit.mesh;
    const std::vector<Vec3>& direct = lit.direct;
    auto relight = [&](double tolerance, bool tail) {
        MrtSettings s = atDepth(2);
        s.tolerance = tolerance;
        s.maxIterations = 400;
        s.tail = tail;
        const MrtSolver solver(*level, mesh, sharedCache(), s);
        return solver.relight(direct);
    };
    const MrtResult converged = relight(1e-7, false);
    ASSERT_TRUE(converged.converged);
    for (double tolerance : {1e-2, 1e-3}) {
        const MrtResult plain = relight(tolerance, false), tailed = relight(tolerance, true);
        EXPECT_EQ(plain.iterations, tailed.iterations);
        const LightingError ePlain = compareLighting(mesh, plain.indirect, converged.indirect);
        const LightingError eTail = compareLighting(mesh, tailed.indirect, converged.indirect);
        std::printf("tolerance %.0e, %d iterations: %.2e of the converged answer without the "
                    "tail (bias %+.2e), %.2e with it (bias %+.2e): %.1fx closer\n",
                    tolerance, plain.iterations, ePlain.relRmse, ePlain.meanBias, eTail.relRmse,
                    eTail.meanBias, ePlain.relRmse / eTail.relRmse);
        EXPECT_LT(eTail.relRmse * 3, ePlain.relRmse) << "tolerance " << tolerance;
        EXPECT_LT(std::abs(eTail.meanBias) * 3, std::abs(ePlain.meanBias)) << tolerance;
    }
}

TEST(MrtPropagation, EveryDepthWithCarryConvergesToOneAnswerVertexByVertex) {
    // With carry, depth only sets how far light jumps per iteration: run to convergence,
    // depths 1, 2 and 3 give one answer. At depth 1 the carry is folded into the exchange
    // (one product, (X + C) c, in place of two), so this also checks the fold on a maze with
    // every kind of turn: dropping the carry there puts depth 1 25 % off (rel_rmse), counting
    // it twice 67 %. Measured at 1e-7: 1.8e-7 (depth 1 against 2) and 1.6e-7 (3 against 2),
    // rel_max 1.7e-6 both; the bounds leave the loop's stopping rule 50x room.
    const LitLevel& lit = maze8();
    auto relight = [&](int depth) {
        MrtSettings s = atDepth(depth);
        s.tolerance = 1e-7;
        s.maxIterations = 400;
        const MrtSolver solver(lit.level, *lit.mesh, sharedCache(), s);
        MrtResult r = solver.relight(lit.direct);
        EXPECT_TRUE(r.converged) << "depth " << depth;
        return r;
    };
    const MrtResult two = relight(2);
    for (int depth : {1, 3}) {
        const MrtResult other = relight(depth);
        const LightingError e = compareLighting(*lit.mesh, other.indirect, two.indirect);
        std::printf("depth %d against depth 2, both to 1e-7 (%d and %d iterations): rel_rmse "
                    "%.2e, rel_max %.2e\n",
                    depth, other.iterations, two.iterations, e.relRmse, e.relMax);
        EXPECT_LT(e.relRmse, 1e-5) << "depth " << depth;
        EXPECT_LT(e.relMax, 1e-4) << "depth " << depth;
    }
}

TEST(MrtPropagation, Bf16ReconstructionStaysWithinItsRoundingOfTheFloatAnswer) {
    // The reconstruction in bfloat16 rounds its operator and the cells' state once, after
    // the bounce loop: the loop (and its iteration count) is the float one, and the answer
    // moves by the rounding alone. On maze8 (resolution 4) measured 3.6e-3 of the float
    // answer (rel_rmse; rel_max 4.1e-2, mean bias +1.4e-4), where MRT's own error against
    // the reference is 0.044. Bound: 2.5 units of bfloat16 rounding (2^-8 each), 1e-2.
    // MrtUpdate.BFloat16UpdateMultipliesAsTheRelightDoes covers the update path.
    const LitLevel& lit = maze8();
    MrtSettings fp32 = atDepth(2), bf16 = atDepth(2);
    bf16.reconstruct = Precision::BFloat16;
    const MrtSolver solver32(lit.level, *lit.mesh, sharedCache(), fp32);
    const MrtSolver solver16(lit.level, *lit.mesh, sharedCache(), bf16);
    const MrtResult a = solver32.relight(lit.direct), b = solver16.relight(lit.direct);
    EXPECT_EQ(a.iterations, b.iterations);
    const LightingError e = compareLighting(*lit.mesh, b.indirect, a.indirect);
    std::printf("maze8, bf16 reconstruction against fp32: rel_rmse %.2e, rel_max %.2e, mean "
                "bias %+.2e\n",
                e.relRmse, e.relMax, e.meanBias);
    EXPECT_GT(e.relRmse, 0); // it does round
    EXPECT_LT(e.relRmse, 1e-2);
    EXPECT_LT(std::abs(e.meanBias), 1e-3);
}

TEST(MrtPropagation, Bf16ProjectionStaysWithinItsRoundingOfTheFloatAnswer) {
    // The projection in bfloat16 rounds the direct light at the vertices and [P; Q + G P]
    // before the bounce loop, which is linear and float: the answer moves by what the
    // rounding does to the projected light, carried through the loop. Each rounding is at
    // most 2^-9 of a value and they fall on either side, so a cell's hundreds of vertices
    // average them out: measured on maze8 (resolution 4) 1.4e-3 of the float answer at
    // depth 0 (rel_max 2.2e-2) and 6.7e-4 at depth 2, where the loop's light from other
    // cells averages more. Bound 2e-3: half of one unit of bfloat16 rounding (2^-8), below
    // what the reconstruction's rounding moves (3.6e-3, above).
    const LitLevel& lit = maze8();
    for (int depth : {0, 2}) {
        MrtSettings fp32 = atDepth(depth), bf16 = atDepth(depth);
        bf16.project = Precision::BFloat16;
        const MrtSolver solver32(lit.level, *lit.mesh, sharedCache(), fp32);
        const MrtSolver solver16(lit.level, *lit.mesh, sharedCache(), bf16);
        const MrtResult a = solver32.relight(lit.direct), b = solver16.relight(lit.direct);
        const LightingError e = compareLighting(*lit.mesh, b.indirect, a.indirect);
        std::printf("maze8, depth %d, bf16 projection against fp32: rel_rmse %.2e, rel_max "
                    "%.2e, mean bias %+.2e, iterations %d / %d\n",
                    depth, e.relRmse, e.relMax, e.meanBias, b.iterations, a.iterations);
        EXPECT_GT(e.relRmse, 0) << depth; // it does round
        EXPECT_LT(e.relRmse, 2e-3) << depth;
        EXPECT_LT(std::abs(e.meanBias), 1e-3) << depth;
        EXPECT_LE(std::abs(b.iterations - a.iterations), 1) << depth;
    }
}

TEST(MrtPropagation, StreamingStoresWriteTheSameAnswer) {
    // Large answers are written with streaming stores (MrtSettings::streamFromBytes): every
    // value must be the one a plain store writes, whatever a cell's alignment. At resolution
    // 4 a face has 25 vertices, so modules have odd vertex counts and cells start on odd and
    // even vertices alike.
    const LitLevel& lit = maze8();
    const Level* level = &lit.level;
    const LevelMesh& mesh = *lit.mesh;
    const std::vector<Vec3>& direct = lit.direct;
    int oddStarts = 0;
    for (std::size_t c = 0; c < level->cells.size(); ++c)
        oddStarts += mesh.cellFirstVertex(static_cast<int>(c)) % 2;
    ASSERT_GT(oddStarts, 0);
    ASSERT_LT(oddStarts, static_cast<int>(level->cells.size()));
    MrtSettings plain = atDepth(2), streamed = atDepth(2);
    streamed.streamFromBytes = 0;
    ASSERT_GT(plain.streamFromBytes, direct.size() * sizeof(Vec3)); // maze8 is below it
    const MrtResult a = MrtSolver(*level, mesh, sharedCache(), plain).relight(direct);
    const MrtResult b = MrtSolver(*level, mesh, sharedCache(), streamed).relight(direct);
    ASSERT_EQ(a.indirect.size(), b.indirect.size());
    for (std::size_t i = 0; i < a.indirect.size(); ++i)
        ASSERT_EQ(a.indirect[i], b.indirect[i]) << "vertex " << i;
}
