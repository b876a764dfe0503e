// Numerical hard cases, each with a bound: high albedo (many bounces), a long corridor, k above
// the prior's rank, a degenerate prior, lights on surfaces / vertices / interfaces / corners,
// no light, extreme intensities, black and near-white albedo, and the float runtime against
// the double precompute. Every test prints what it measured (condition numbers, iterations,
// worst negatives, errors) so the numbers in the report can be re-read from the test log.
#include "TestLevels.h"

#include "mrt/precompute/InModuleTransfer.h"
#include "mrt/precompute/LightingPrior.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightingError.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/transport/LitMesh.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <tuple>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

constexpr int kResolution = 4;

/// One cache folder per test program and precompute setting (interface operators take about
/// a second per resolution), removed at exit.
ModuleCache& cacheFor(int resolution, int samples = PriorSettings{}.samples, int kMax = 64) {
    struct Entry {
        std::string dir;
        std::unique_ptr<ModuleCache> cache;
    };
    static std::map<std::tuple<int, int, int>, Entry> caches;
    Entry& e = caches[{resolution, samples, kMax}];
    if (!e.cache) {
        e.dir = test::cacheDir("numerics-r" + std::to_string(resolution) + "-s" +
                               std::to_string(samples) + "-k" + std::to_string(kMax));
        PrecomputeSettings s;
        s.resolution = resolution;
        s.prior.samples = samples;
        s.basis.kMax = kMax;
        e.cache = std::make_unique<ModuleCache>(e.dir, s);
    }
    return *e.cache;
}

MrtSettings mrtSettings(int depth = 2, int k = 16) {
    MrtSettings s;
    s.depth = depth;
    s.k = k;
    return s;
}

/// The lighting of a level by MRT, with the mesh and direct light it ran on.
struct MrtLit {
    LevelMesh mesh;
    std::vector<Vec3> direct;
    MrtResult result;
};

MrtLit relightMrt(const Level& level, int resolution, const MrtSettings& settings,
                  ModuleCache* cache = nullptr) {
    MrtLit lit{LevelMesh(level, resolution), {}, {}};
    RayScene scene(lit.mesh);
    lit.direct = computeDirectIrradiance(lit.mesh, scene, level.lights);
    const MrtSolver solver(level, lit.mesh, cache ? *cache : cacheFor(resolution), settings);
    lit.result = solver.relight(lit.direct);
    return lit;
}

bool allFinite(const std::vector<Vec3>& values) {
    for (const Vec3& v : values)
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
            return false;
    return true;
}

/// Most negative value over vertices and channels, relative to the area-weighted mean of the
/// positive reference scale `scale` (0 when nothing is negative).
double worstNegative(const std::vector<Vec3>& values, double scale) {
    double worst = 0;
    for (const Vec3& v : values)
        for (int c = 0; c < 3; ++c)
            worst = std::min(worst, v[c]);
    return scale > 0 ? worst / scale : worst;
}

/// Area-weighted mean over vertices and channels.
double areaMean(const LevelMesh& mesh, const std::vector<Vec3>& values) {
    double sum = 0, area = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
        sum += mesh.vertices()[i].area * mean(values[i]);
        area += mesh.vertices()[i].area;
    }
    return area > 0 ? sum / area : 0;
}

/// Power per channel, W: sum of irradiance x area.
Vec3 channelPower(const LevelMesh& mesh, const std::vector<Vec3>& values) {
    Vec3 p;
    for (std::size_t i = 0; i < values.size(); ++i)
        p += values[i] * mesh.vertices()[i].area;
    return p;
}

/// Condition number of the Jacobi-preconditioned reference system for uniform albedo rho:
/// I - rho S with S = A^-1/2 G A^-1/2 (symmetric), so kappa = (1 - rho l_min) / (1 - rho l_max).
struct Conditioning {
    double lambdaMin = 0, lambdaMax = 0, kappa = 0;
};
Conditioning referenceConditioning(const TransferMatrix& g, double rho) {
    const auto n = static_cast<Eigen::Index>(g.size());
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
        for (auto k = g.rowStart()[i]; k < g.rowStart()[i + 1]; ++k) {
            const auto j = static_cast<Eigen::Index>(g.columns()[k]);
            s(i, j) = g.values()[k] / std::sqrt(g.areas()[i] * g.areas()[j]);
        }
    s = 0.5 * (s + s.transpose()).eval();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s, Eigen::EigenvaluesOnly);
    Conditioning c;
    c.lambdaMin = eig.eigenvalues().minCoeff();
    c.lambdaMax = eig.eigenvalues().maxCoeff();
    c.kappa = (1 - rho * c.lambdaMin) / (1 - rho * c.lambdaMax);
    return c;
}

/// The incoming fields after `iterations` bounce iterations (no early stop), flattened.
Eigen::VectorXd fieldsAfter(const Level& level, const LevelMesh& mesh,
                            const std::vector<Vec3>& direct, int depth, int iterations) {
    MrtSettings s = mrtSettings(depth);
    s.tolerance = 0;
    s.maxIterations = iterations;
    s.tail = false; // the loop's own iterates, not their estimated limit
    const MrtResult r = MrtSolver(level, mesh, cacheFor(mesh.resolution()), s).relight(direct);
    std::vector<float> all;
    for (const Eigen::VectorXf& f : r.incomingFields)
        all.insert(all.end(), f.data(), f.data() + f.size());
    Eigen::VectorXd out(static_cast<Eigen::Index>(all.size()));
    for (std::size_t i = 0; i < all.size(); ++i)
        out(static_cast<Eigen::Index>(i)) = all[i];
    return out;
}

/// Contraction factor of the bounce loop: ratio of successive field changes, late in the run.
double bounceContraction(const Level& level, const LevelMesh& mesh,
                         const std::vector<Vec3>& direct, int depth, int at) {
    const Eigen::VectorXd a = fieldsAfter(level, mesh, direct, depth, at - 1);
    const Eigen::VectorXd b = fieldsAfter(level, mesh, direct, depth, at);
    const Eigen::VectorXd c = fieldsAfter(level, mesh, direct, depth, at + 1);
    const double before = (b - a).norm();
    return before > 0 ? (c - b).norm() / before : 0.0;
}

/// A ring of eight cells around an empty centre: closed, every open side meets an open side.
Level ring(double rho) {
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::Corner, 90),
                                      test::cell(1, 0, ModuleType::Corridor, 90),
                                      test::cell(2, 0, ModuleType::Corner, 180),
                                      test::cell(2, 1, ModuleType::Corridor, 0),
                                      test::cell(2, 2, ModuleType::Corner, 270),
                                      test::cell(1, 2, ModuleType::Corridor, 90),
                                      test::cell(0, 2, ModuleType::Corner, 0),
                                      test::cell(0, 1, ModuleType::Corridor, 0)},
                                     rho);
    level.lights.push_back(test::pointLight({1.7, 2.3, 2.1}, {20, 20, 20}));
    return level;
}

/// A straight corridor of `length` cells along +x, closed by dead ends, lit in the first.
Level corridor(int length, double rho = 0.5) {
    Level level = test::uniformLevel({}, rho);
    level.cells.push_back(test::cell(0, 0, ModuleType::DeadEnd, 90));
    for (int x = 1; x + 1 < length; ++x)
        level.cells.push_back(test::cell(x, 0, ModuleType::Corridor, 90));
    level.cells.push_back(test::cell(length - 1, 0, ModuleType::DeadEnd, 270));
    level.lights.push_back(test::pointLight({1.5, 2.6, 1.9}, {20, 20, 20}));
    return level;
}

/// Closed-enclosure energy bound per channel: indirect <= rho_max / (1 - rho_max) direct.
void expectWithinEnergyBound(const LevelMesh& mesh, const std::vector<Vec3>& direct,
                             const std::vector<Vec3>& indirect, double rhoMax,
                             double slack = 1e-4) {
    const Vec3 d = channelPower(mesh, direct), i = channelPower(mesh, indirect);
    for (int c = 0; c < 3; ++c)
        EXPECT_LE(i[c], rhoMax / (1 - rhoMax) * d[c] * (1 + slack) + 1e-30) << "channel " << c;
}

} // namespace

// ---- Many bounces ---------------------------------------------------------------------------

TEST(StabilityNumerics, HighAlbedoClosedRoomReferenceStaysAccurate) {
    // rho = 0.99 in a sealed room: indirect / direct = rho / (1 - rho) = 99 exactly. The
    // preconditioned system's condition number is about 2 / (1 - rho); CG must still converge
    // and keep the energy balance (a form-factor row-sum error d shifts it by ~d / (1-rho)^2).
    for (double rho : {0.9, 0.99}) {
        const Level level = test::closedRoom(rho);
        const LevelMesh mesh(level, kResolution);
        RayScene scene(mesh);
        const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
        const TransferMatrix transfer(mesh, scene);
        ReferenceSettings settings;
        settings.tolerance = 1e-8;
        const ReferenceSolution ref =
            solveReference(transfer, test::albedos(mesh), direct, settings);
        const Conditioning cond = referenceConditioning(transfer, rho);
        double rowMin = 1e9, rowMax = 0;
        for (std::size_t i = 0; i < transfer.size(); ++i) {
            rowMin = std::min(rowMin, transfer.rowSum(i));
            rowMax = std::max(rowMax, transfer.rowSum(i));
        }
        const LightingPower p = lightingPower(mesh, direct, ref.indirect);
        const double ratio = p.indirect / p.direct, exact = rho / (1 - rho);
        std::printf("closed room rho %.2f: kappa %.1f (S eigenvalues [%.4f, %.6f]), F rows "
                    "[%.7f, %.7f], CG %d iterations, indirect/direct %.4f (exact %.4f)\n",
                    rho, cond.kappa, cond.lambdaMin, cond.lambdaMax, rowMin, rowMax,
                    ref.channels[0].iterations, ratio, exact);
        EXPECT_TRUE(ref.channels[0].converged);
        EXPECT_LT(cond.kappa, 2.5 / (1 - rho));
        EXPECT_NEAR(ratio, exact, 0.01 * exact);
        EXPECT_TRUE(allFinite(ref.indirect));
        EXPECT_GE(worstNegative(ref.indirect, 1), 0.0);
    }
}

// At rho = 0.99 the bounce loop between the two dead ends contracts by ~0.95 per iteration
// (HighAlbedoBounceLoopContractionIsMeasured): it needs ~80 of the default 100 iterations, and
// the stopping test (change <= tolerance * norm) leaves an error of about 20 x the tolerance:
// the loop alone ended 1.6 % short of rho / (1 - rho) (4 % before the field basis held the
// uniform field). The loop's tail (MrtSettings::tail) adds that rest: measured 0.06 % over.
TEST(StabilityNumerics, HighAlbedoClosedRoomMrtBounceSeriesConverges) {
    const Level level = test::closedRoom(0.99);
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-10);
    for (int depth : {1, 2}) {
        const MrtLit lit = relightMrt(level, kResolution, mrtSettings(depth, 64));
        const LightingError e = compareLighting(lit.mesh, lit.result.indirect, ref.solution.indirect);
        const LightingPower p = lightingPower(lit.mesh, lit.direct, lit.result.indirect);
        std::printf("closed room rho 0.99, depth %d: %d iterations, converged %d, indirect/direct "
                    "%.3f (exact 99), rel_rmse %.4f, mean_bias %+.4f\n",
                    depth, lit.result.iterations, lit.result.converged ? 1 : 0,
                    p.indirect / p.direct, e.relRmse, e.meanBias);
        EXPECT_TRUE(lit.result.converged) << "depth " << depth;
        EXPECT_NEAR(p.indirect / p.direct, 99.0, 0.01 * 99.0) << "depth " << depth;
        EXPECT_LT(std::abs(e.meanBias), 0.01) << "depth " << depth;
    }
}

TEST(StabilityNumerics, HighAlbedoBounceLoopContractionIsMeasured) {
    // What the disabled test above runs into, measured: the contraction factor q of the bounce
    // loop (ratio of successive field changes) in the closed room and the ring. The loop's
    // fixed-point error after stopping is about change * q / (1 - q).
    for (double rho : {0.5, 0.9, 0.99}) {
        for (int shape = 0; shape < 2; ++shape) {
            const Level level = shape == 0 ? test::closedRoom(rho) : ring(rho);
            const LevelMesh mesh(level, kResolution);
            RayScene scene(mesh);
            const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
            const double q = bounceContraction(level, mesh, direct, 2, 8);
            const MrtResult r =
                MrtSolver(level, mesh, cacheFor(kResolution), mrtSettings(2)).relight(direct);
            std::printf("%s rho %.2f: bounce contraction q %.4f, %d iterations to 1e-4 "
                        "(converged %d), error factor 1/(1-q) %.1f\n",
                        shape == 0 ? "closed room" : "ring", rho, q, r.iterations,
                        r.converged ? 1 : 0, 1 / (1 - q));
            EXPECT_LT(q, 1.0) << "the bounce series diverges";
            EXPECT_TRUE(allFinite(r.indirect));
        }
    }
}

/// MRT against the reference in the ring, with as many bounce iterations as the series needs.
struct RingRun {
    LightingError error;
    double referenceRatio = 0, mrtRatio = 0; ///< indirect / direct power
    int iterations = 0;
    bool converged = false, finite = false;
};
RingRun ringRun(double rho, int depth) {
    const Level level = ring(rho);
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-10);
    MrtSettings s = mrtSettings(depth, 64);
    s.maxIterations = 3000;
    s.tolerance = 1e-6;
    const MrtLit lit = relightMrt(level, kResolution, s);
    RingRun run;
    run.error = compareLighting(lit.mesh, lit.result.indirect, ref.solution.indirect);
    const LightingPower pr = lightingPower(ref.mesh, ref.direct, ref.solution.indirect);
    const LightingPower pm = lightingPower(lit.mesh, lit.direct, lit.result.indirect);
    run.referenceRatio = pr.indirect / pr.direct;
    run.mrtRatio = pm.indirect / pm.direct;
    run.iterations = lit.result.iterations;
    run.converged = lit.result.converged;
    run.finite = allFinite(lit.result.indirect);
    std::printf("ring rho %.2f depth %d: reference indirect/direct %.3f (exact %.3f), MRT %.3f "
                "after %d iterations (converged %d); rel_rmse %.4f, mean_bias %+.4f\n",
                rho, depth, run.referenceRatio, rho / (1 - rho), run.mrtRatio, run.iterations,
                run.converged ? 1 : 0, run.error.relRmse, run.error.meanBias);
    return run;
}

TEST(StabilityNumerics, HighAlbedoRingStaysFiniteAndBelowTheEnergyBound) {
    // The ring (corners and corridors around an empty centre) at rho up to 0.9, run to
    // convergence: finite, below the enclosure bound, within a bound of the reference. MRT
    // loses a little light at every interface crossing (and at depth 1 all light that would
    // cross a cell without touching it), so its deficit grows with the number of bounces:
    // measured at depth 2, -3 % at rho 0.5 and -13 % at rho 0.9 (depth 1: -15 %, -47 %).
    for (double rho : {0.5, 0.9})
        for (int depth : {1, 2}) {
            const RingRun run = ringRun(rho, depth);
            EXPECT_NEAR(run.referenceRatio, rho / (1 - rho), 0.01 * rho / (1 - rho));
            EXPECT_TRUE(run.converged && run.finite);
            EXPECT_LE(run.mrtRatio, rho / (1 - rho) * 1.02);
            if (depth == 2) {
                EXPECT_LT(run.error.relRmse, rho < 0.6 ? 0.1 : 0.2);
                EXPECT_LT(std::abs(run.error.meanBias), rho < 0.6 ? 0.05 : 0.2);
            }
        }
}

// At rho = 0.99 light makes hundreds of interface crossings, so any loss per crossing
// compounds. Two losses made this ring 60 % too dark at depth 2 (8 % at depth 4): light still
// travelling after `depth` cells was dropped (now carried on), and projecting a field on the
// interface basis lost ~0.1 % of its flux (the basis now holds the uniform field, so every
// projection keeps the flux). Measured after both: 0.06 % too bright, 420 iterations.
TEST(StabilityNumerics, NearWhiteRingKeepsItsEnergy) {
    for (int depth : {2, 4}) {
        const RingRun run = ringRun(0.99, depth);
        EXPECT_NEAR(run.referenceRatio, 99.0, 0.02 * 99.0);
        EXPECT_TRUE(run.converged && run.finite);
        EXPECT_LT(run.error.relRmse, 0.15) << "depth " << depth;
        EXPECT_LT(std::abs(run.error.meanBias), 0.1) << "depth " << depth;
    }
}

TEST(StabilityNumerics, TwoHundredCellCorridor) {
    // Light enters at one end of a 200-cell corridor: the loop converges, nothing is NaN, the
    // far end gets (almost) nothing, and the near end matches a 20-cell corridor's.
    const MrtLit longOne = relightMrt(corridor(200), 2, mrtSettings(2));
    const MrtLit shortOne = relightMrt(corridor(20), 2, mrtSettings(2));
    EXPECT_TRUE(longOne.result.converged);
    EXPECT_TRUE(allFinite(longOne.result.indirect));
    const double meanNear = areaMean(longOne.mesh, longOne.result.indirect);
    double near = 0, nearShort = 0, far = 0;
    for (int cell = 0; cell < 5; ++cell)
        for (int i = 0; i < longOne.mesh.cellVertexCount(cell); ++i) {
            near += std::abs(mean(longOne.result.indirect[longOne.mesh.cellFirstVertex(cell) + i]));
            nearShort +=
                std::abs(mean(shortOne.result.indirect[shortOne.mesh.cellFirstVertex(cell) + i]));
        }
    for (int cell = 100; cell < 200; ++cell)
        for (int i = 0; i < longOne.mesh.cellVertexCount(cell); ++i)
            far = std::max(far, std::abs(mean(
                                    longOne.result.indirect[longOne.mesh.cellFirstVertex(cell) + i])));
    double maxNear = 0;
    for (int i = 0; i < longOne.mesh.cellVertexCount(0); ++i)
        maxNear = std::max(maxNear, mean(longOne.result.indirect[i]));
    std::printf("corridor of 200: %d iterations, near-end sum %.6g (20 cells: %.6g), far half "
                "max |e| %.3e of the first cell's max, worst negative %.2e of mean\n",
                longOne.result.iterations, near, nearShort, far / maxNear,
                worstNegative(longOne.result.indirect, meanNear));
    EXPECT_NEAR(near, nearShort, 1e-3 * nearShort);
    EXPECT_LT(far, 1e-4 * maxNear);
    expectWithinEnergyBound(longOne.mesh, longOne.direct, longOne.result.indirect, 0.5);

    // A 40-cell corridor against the reference: what remains is the interface discretization.
    const Level level = corridor(40);
    const test::Solved ref = test::solveLevel(level, 2, 1e-10);
    const MrtLit lit = relightMrt(level, 2, mrtSettings(2));
    const LightingError e = compareLighting(lit.mesh, lit.result.indirect, ref.solution.indirect);
    std::printf("corridor of 40 at resolution 2: rel_rmse %.4f, mean_bias %+.4f\n", e.relRmse,
                e.meanBias);
    EXPECT_LT(e.relRmse, 0.15);
    EXPECT_LT(std::abs(e.meanBias), 0.08);
}

// ---- Bases: rank and degenerate priors ----------------------------------------------------------

TEST(StabilityNumerics, KLargerThanThePriorsRank) {
    // A prior of a handful of samples (5 over all types: one interior light per type, two per
    // open side, plus the interface fields) and k = 100000: the floored directions keep the
    // basis complete, so the result is the exact in-module transfer up to float round-off.
    ModuleCache& cache = cacheFor(kResolution, 5, 100000);
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::Tee, 90)}, 0.6);
    level.lights.push_back(test::pointLight({1.3, 2.9, 0.7}, {30, 20, 10}));
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-12);
    const auto module = cache.get(moduleVariantOf(level, 0));
    for (BasisType type : kAllBasisTypes) {
        const ModuleBasis& b = module->basis(0, type);
        const MrtLit lit = relightMrt(level, kResolution, [&] {
            MrtSettings s = mrtSettings(0, 100000);
            s.basis = type;
            return s;
        }(), &cache);
        const LightingError e = compareLighting(lit.mesh, lit.result.indirect, ref.solution.indirect);
        const double cond = b.singularValues(0) / b.singularValues(b.kMax() - 1);
        std::printf("prior of %d samples, %s basis: kept %d of %d vertices, sigma_1/sigma_k "
                    "%.3e, rel_rmse %.2e\n",
                    module->priorSamples, basisTypeName(type), b.kMax(), module->vertexCount,
                    cond, e.relRmse);
        EXPECT_TRUE(allFinite(lit.result.indirect));
        EXPECT_TRUE(b.directFromCoeff.allFinite() && b.indirectFromCoeff.allFinite());
        if (type != BasisType::IndirectFirst) {
            // Complete bases (the floor keeps every direction): exact up to float.
            EXPECT_EQ(b.kMax(), module->vertexCount);
            EXPECT_LT(e.relRmse, 1e-4) << basisTypeName(type);
        } else {
            // Indirect-first spans only what the prior lit: bounded, not exact.
            EXPECT_LE(b.kMax(), module->priorSamples);
            EXPECT_LT(e.relRmse, 1.0) << basisTypeName(type);
        }
    }
}

TEST(StabilityNumerics, DegeneratePriorAllSamplesAtOnePoint) {
    // Every prior sample is the same light: the prior has rank 1. The bases must stay finite;
    // the sampled light is reproduced exactly by every basis; a held-out light is exact for the
    // complete bases (hybrid, direct-first) and bounded for indirect-first.
    const ModuleMesh mesh(ModuleType::Corner, kResolution, 4.0);
    Materials materials;
    materials.wall = {0.8, 0.8, 0.8};
    const InModuleTransfer t = computeInModuleTransfer(mesh, materials);
    Light sampled = test::pointLight({2.0, 2.0, 2.0}, {1, 1, 1});
    const Eigen::VectorXd column = moduleDirectIrradiance(mesh, sampled);
    Eigen::MatrixXd prior(column.size(), 50);
    for (Eigen::Index c = 0; c < prior.cols(); ++c)
        prior.col(c) = column;
    Eigen::VectorXd area(column.size());
    for (Eigen::Index i = 0; i < area.size(); ++i)
        area(i) = mesh.vertices()[i].area;
    BasisSettings complete;
    complete.kMax = 100000;
    const auto bases = buildModuleBases(t.transfer[0], prior, area, complete);
    const Eigen::VectorXd heldOut =
        moduleDirectIrradiance(mesh, test::pointLight({0.7, 3.1, 1.2}, {1, 1, 1}));
    auto relError = [&](const ModuleBasis& b, int k, const Eigen::VectorXd& e) {
        const Eigen::VectorXd exact = t.transfer[0] * e;
        const Eigen::VectorXd approx = b.indirectFromCoeff.leftCols(k) * (b.projectionForRank(k) * e);
        return std::sqrt(area.dot((approx - exact).cwiseAbs2()) / area.dot(exact.cwiseAbs2()));
    };
    for (const ModuleBasis& b : bases) {
        const int k = b.kMax();
        const double cond = b.singularValues(0) / b.singularValues(k - 1);
        if (b.type != BasisType::IndirectFirst)
            EXPECT_EQ(k, column.size()) << basisTypeName(b.type); // complete
        const double own = relError(b, k, column), held = relError(b, k, heldOut);
        const double own1 = relError(b, 1, column);
        std::printf("rank-1 prior, %s basis: k %d, sigma_1/sigma_k %.3e, sampled light %.2e "
                    "(k = 1: %.2e), held-out %.2e\n",
                    basisTypeName(b.type), k, cond, own, own1, held);
        EXPECT_TRUE(b.directFromCoeff.allFinite() && b.indirectFromCoeff.allFinite() &&
                    b.projectionForRank(k).allFinite());
        EXPECT_LT(own1, 1e-9) << basisTypeName(b.type);
        if (b.type == BasisType::IndirectFirst) {
            EXPECT_EQ(k, 1); // rank 1: everything else is below the truncation threshold
            EXPECT_LT(held, 1.0);
        } else {
            EXPECT_LT(held, 1e-8) << basisTypeName(b.type);
        }
    }
}

// ---- Singular light placements ------------------------------------------------------------------

TEST(StabilityNumerics, LightsOnSurfacesVerticesInterfacesAndCorners) {
    // Two open cells (a corridor pair, closed by dead ends) and a sealed pair behind a
    // back-to-back wall. Lights exactly on the floor, on a vertex, on the interface plane
    // between two cells, in a floor corner, in a ceiling corner and on the wall between the
    // sealed rooms: direct light stays finite (clamped at r_min), MRT stays finite, at most
    // slightly negative, and within a bound of the reference.
    Level base = test::uniformLevel({test::cell(0, 0, ModuleType::DeadEnd, 90),
                                     test::cell(1, 0, ModuleType::DeadEnd, 270),
                                     test::cell(2, 0, ModuleType::DeadEnd, 90),
                                     test::cell(3, 0, ModuleType::DeadEnd, 270)},
                                    0.7);
    struct Case {
        const char* name;
        Vec3 position;
    };
    const Case cases[] = {{"on the floor", {2.3, 0.0, 1.7}},
                          {"on a floor vertex", {2.0, 0.0, 1.0}},
                          {"on the interface plane", {4.0, 2.0, 2.0}},
                          {"on an interface edge (floor)", {4.0, 0.0, 2.0}},
                          {"in a floor corner", {0.0, 0.0, 0.0}},
                          {"in a ceiling corner", {8.0, 4.0, 4.0}},
                          {"on the back-to-back wall", {8.0, 2.0, 2.0}}};
    for (const Case& c : cases) {
        Level level = base;
        level.lights.push_back(test::pointLight(c.position, {10, 10, 10}));
        const test::Solved ref = test::solveLevel(level, kResolution, 1e-8);
        const MrtLit lit = relightMrt(level, kResolution, mrtSettings(2));
        const LightingError e = compareLighting(lit.mesh, lit.result.indirect, ref.solution.indirect);
        double maxDirect = 0;
        for (const Vec3& d : lit.direct)
            maxDirect = std::max(maxDirect, d.x);
        const double rMin = minLightDistance(4.0, kResolution);
        const double neg = worstNegative(lit.result.indirect, e.referenceMean);
        std::printf("light %-30s max direct %.4g (bound pi I / h^2 = %.4g), rel_rmse %.4f, "
                    "mean_bias %+.4f, worst negative %.2e of mean\n",
                    c.name, maxDirect, 10 / (rMin * rMin), e.relRmse, e.meanBias, neg);
        EXPECT_TRUE(allFinite(lit.direct)) << c.name;
        EXPECT_TRUE(allFinite(lit.result.indirect)) << c.name;
        EXPECT_LE(maxDirect, 10 / (rMin * rMin) * (1 + 1e-9)) << c.name;
        EXPECT_GT(neg, -0.05) << c.name;
        EXPECT_LT(e.relRmse, 0.35) << c.name;
        EXPECT_LT(std::abs(e.meanBias), 0.15) << c.name;
        // The rooms are closed with one albedo: the bound is an equality for the exact solution
        // (the reference meets it to 1e-4) and MRT may sit above it by its own energy error.
        expectWithinEnergyBound(ref.mesh, ref.direct, ref.solution.indirect, 0.7, 1e-4);
        expectWithinEnergyBound(lit.mesh, lit.direct, lit.result.indirect, 0.7, 0.02);
    }
}

TEST(StabilityNumerics, NoLightGivesExactlyZero) {
    Level level = test::smallMaze();
    level.lights.clear();
    const MrtLit lit = relightMrt(level, kResolution, mrtSettings(2));
    const test::Solved ref = test::solveLevel(level, kResolution);
    for (std::size_t i = 0; i < lit.result.indirect.size(); ++i) {
        ASSERT_EQ(lit.direct[i], Vec3{}) << i;
        ASSERT_EQ(lit.result.indirect[i], Vec3{}) << i;
        ASSERT_EQ(ref.solution.indirect[i], Vec3{}) << i;
    }
    EXPECT_TRUE(lit.result.converged);
    const LightingError e = compareLighting(lit.mesh, lit.result.indirect, ref.solution.indirect);
    EXPECT_EQ(e.relRmse, 0.0);
}

TEST(StabilityNumerics, IntensitiesFromOneMillionthToOneMillion) {
    // The runtime is linear: scaling the light by s scales every value by s, to float
    // round-off, across twelve orders of magnitude; a level holding both extremes stays finite.
    const Level level = test::smallMaze();
    const MrtLit unit = relightMrt(level, kResolution, mrtSettings(2));
    double scaleOfUnit = 0;
    for (const Vec3& v : unit.result.indirect)
        scaleOfUnit = std::max(scaleOfUnit, std::abs(v.x) + std::abs(v.y) + std::abs(v.z));
    for (double s : {1e-6, 1e-3, 1e3, 1e6}) {
        Level scaled = level;
        for (Light& l : scaled.lights)
            l.intensity = l.intensity * s;
        const MrtLit lit = relightMrt(scaled, kResolution, mrtSettings(2));
        double worst = 0;
        for (std::size_t i = 0; i < lit.result.indirect.size(); ++i)
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(lit.result.indirect[i][c] / s -
                                                 unit.result.indirect[i][c]));
        std::printf("intensity x %.0e: %d iterations (unit: %d), max |e/s - e_1| %.2e of max\n", s,
                    lit.result.iterations, unit.result.iterations, worst / scaleOfUnit);
        EXPECT_TRUE(allFinite(lit.result.indirect));
        EXPECT_LT(worst, 1e-5 * scaleOfUnit) << s;
    }
    Level both = level;
    both.lights[0].intensity = {1e6, 1e6, 1e6};
    both.lights[1].intensity = {1e-6, 1e-6, 1e-6};
    const MrtLit mixed = relightMrt(both, kResolution, mrtSettings(2));
    EXPECT_TRUE(allFinite(mixed.result.indirect));
    EXPECT_TRUE(mixed.result.converged);
}

TEST(StabilityNumerics, BlackAndNearWhiteAlbedo) {
    // Black everywhere: no indirect light at all, exactly. Black floor under near-white walls:
    // finite, below the energy bound, close to the reference.
    {
        const Level level = [] {
            Level l = test::smallMaze();
            l.materials.floor = l.materials.ceiling = l.materials.wall = {0, 0, 0};
            return l;
        }();
        const MrtLit lit = relightMrt(level, kResolution, mrtSettings(2));
        const test::Solved ref = test::solveLevel(level, kResolution);
        for (std::size_t i = 0; i < lit.result.indirect.size(); ++i) {
            ASSERT_EQ(lit.result.indirect[i], Vec3{}) << i;
            ASSERT_EQ(ref.solution.indirect[i], Vec3{}) << i;
        }
    }
    Level level = test::smallMaze();
    level.materials.floor = {0, 0, 0};
    level.materials.ceiling = {0.95, 0.95, 0.95};
    level.materials.wall = {0.99, 0.0, 0.5};
    const test::Solved ref = test::solveLevel(level, kResolution, 1e-10);
    MrtSettings s = mrtSettings(2);
    s.maxIterations = 1000;
    const MrtLit lit = relightMrt(level, kResolution, s);
    const LightingError e = compareLighting(lit.mesh, lit.result.indirect, ref.solution.indirect);
    std::printf("black floor, near-white walls: %d iterations, rel_rmse %.4f, mean_bias %+.4f, "
                "worst negative %.2e of mean\n",
                lit.result.iterations, e.relRmse, e.meanBias,
                worstNegative(lit.result.indirect, e.referenceMean));
    EXPECT_TRUE(lit.result.converged);
    EXPECT_TRUE(allFinite(lit.result.indirect));
    expectWithinEnergyBound(lit.mesh, lit.direct, lit.result.indirect, 0.99);
    EXPECT_LT(e.relRmse, 0.2);
    EXPECT_LT(std::abs(e.meanBias), 0.1);
}

// ---- Float runtime, double precompute -----------------------------------------------------------

TEST(StabilityNumerics, FloatRuntimeAgreesWithTheDoublePrecompute) {
    // One module alone (depth 0): the runtime computes e_ind = B_ind (B_d+ e_d) in float from
    // the double bases. Against the same product in double, the worst vertex differs by at most
    // 1e-4 of the largest value, for every type, near-white albedo and extreme intensities.
    const PrecomputeSettings& ps = cacheFor(kResolution).settings();
    (void)ps;
    double worstOverall = 0;
    for (ModuleType type : kAllModuleTypes)
        for (double intensity : {1e-6, 1.0, 1e6}) {
            Level level = test::uniformLevel({test::cell(0, 0, type, 0)}, 0.95);
            level.materials.wall = {0.99, 0.5, 0.05};
            level.lights.push_back(test::pointLight({1.1, 0.5, 2.9}, Vec3{1, 1, 1} * intensity));
            level.lights.push_back(test::pointLight({3.0, 3.7, 1.0}, Vec3{3, 2, 1} * intensity));
            const MrtLit lit = relightMrt(level, kResolution, mrtSettings(0, 64));
            const auto module = cacheFor(kResolution).get(moduleVariantOf(level, 0));
            const int k = std::min(64, module->basis(0, BasisType::Hybrid).kMax());
            double worst = 0, largest = 0;
            for (int c = 0; c < 3; ++c) {
                const ModuleBasis& b = module->basis(c, BasisType::Hybrid);
                Eigen::VectorXd e(module->vertexCount);
                for (int i = 0; i < module->vertexCount; ++i)
                    e(i) = lit.direct[i][c];
                const Eigen::VectorXd exact =
                    b.indirectFromCoeff.leftCols(k) * (b.projectionForRank(k) * e);
                for (int i = 0; i < module->vertexCount; ++i) {
                    worst = std::max(worst, std::abs(lit.result.indirect[i][c] - exact(i)));
                    largest = std::max(largest, std::abs(exact(i)));
                }
            }
            worstOverall = std::max(worstOverall, worst / largest);
            EXPECT_LT(worst, 1e-4 * largest) << moduleTypeName(type) << " x " << intensity;
        }
    std::printf("float runtime vs double precompute: worst vertex %.2e of the largest value\n",
                worstOverall);
    // The conditioning of the default bases (hybrid, grey 0.95 walls 0.99/0.5/0.05 variant).
    for (ModuleType type : kAllModuleTypes) {
        Level level = test::uniformLevel({test::cell(0, 0, type, 0)}, 0.6);
        const auto module = cacheFor(kResolution).get(moduleVariantOf(level, 0));
        const Eigen::VectorXd& sv = module->basis(0, BasisType::Hybrid).singularValues;
        std::printf("%s (rho 0.6, %d vertices, %d prior samples): hybrid sigma_1/sigma_16 %.3e, "
                    "sigma_1/sigma_64 %.3e, truncation threshold %.0e\n",
                    moduleTypeName(type), module->vertexCount, module->priorSamples,
                    sv(0) / sv(std::min<Eigen::Index>(15, sv.size() - 1)),
                    sv(0) / sv(std::min<Eigen::Index>(63, sv.size() - 1)),
                    BasisSettings{}.truncation);
    }
}
