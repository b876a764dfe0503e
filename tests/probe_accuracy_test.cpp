// Probe irradiance against the reference: the reference solve's radiosity gathered with
// Embree rays (RadianceGather.h) at the same points and normals (+-X, +-Y, +-Z).
//
// The sample levels (levels/default.json, levels/maze8.json at resolution 8) take a few
// seconds of reference solve each (SampleLevels).
#include "TestLevels.h"

#include "mrt/level/LevelIO.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/LightingError.h"
#include "mrt/runtime/ProbeError.h"
#include "mrt/transport/RadianceGather.h"
#include "mrt/util/ParallelFor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

ModuleCache& cacheFor(int resolution) {
    static std::map<int, std::unique_ptr<ModuleCache>> caches;
    auto& c = caches[resolution];
    if (!c) {
        PrecomputeSettings s;
        s.resolution = resolution;
        c = std::make_unique<ModuleCache>(test::cacheDir("defaults-r" + std::to_string(resolution)), s);
    }
    return *c;
}

/// Everything one comparison needs: the reference (solve + radiosity + ray scene) and the
/// MRT probes of the same level.
struct Setup {
    test::Solved ref;
    std::vector<Vec3> radiosity;
    std::unique_ptr<RayScene> scene;
    std::unique_ptr<LightProbes> probes;
    MrtResult mrt;
};

std::unique_ptr<Setup> prepare(const Level& level, int resolution, const MrtSettings& mrt,
                               const ProbeSettings& ps = {}) {
    auto s = std::make_unique<Setup>(Setup{test::solveLevel(level, resolution, 1e-8), {},
                                           nullptr, nullptr, {}});
    s->scene = std::make_unique<RayScene>(s->ref.mesh);
    for (std::size_t i = 0; i < s->ref.mesh.vertices().size(); ++i)
        s->radiosity.push_back(s->ref.mesh.vertices()[i].albedo *
                               (s->ref.direct[i] + s->ref.solution.indirect[i]));
    ModuleCache& cache = cacheFor(resolution);
    const MrtSolver solver(level, s->ref.mesh, cache, mrt);
    s->probes = std::make_unique<LightProbes>(level, s->ref.mesh, cache, mrt, ps);
    s->mrt = solver.relight(s->ref.direct);
    s->probes->update(s->mrt, s->ref.direct);
    return s;
}

/// The probes' error against the reference gathered at `points` (each facing six ways).
ProbeError measure(const Setup& s, const std::vector<Vec3>& points, int raysPerAxis) {
    return compareProbes(*s.probes,
                         gatherProbeSamples(s.ref.mesh, *s.scene, s.radiosity, points, raysPerAxis));
}

std::vector<Vec3> probeCentres(const LightProbes& p) {
    std::vector<Vec3> out;
    for (int i = 0; i < p.probeCount(); ++i)
        out.push_back(p.probePosition(i));
    return out;
}

void print(const char* what, const ProbeError& e) {
    std::printf("  %-28s rel_rmse %.4f  rel_mean_abs %.4f  mean_bias %+.4f  (mean %.3f W/m^2, "
                "%d points x 6 normals)\n",
                what, e.relRmse, e.relMeanAbs, e.meanBias, e.referenceMean, e.samples);
}

} // namespace

TEST(ProbeAccuracy, GatherOfAUniformRoomIsItsRadiosity) {
    // The reference gather itself: radiosity 1 on every surface of a closed room gives
    // irradiance 1 facing anywhere (the cosine-weighted estimator of a constant is exact).
    const Level level = test::closedRoom(0.5);
    const LevelMesh mesh(level, 4);
    const RayScene scene(mesh);
    const std::vector<Vec3> ones(mesh.vertices().size(), Vec3{1, 1, 1});
    for (const Vec3& n : kAxisNormals) {
        const Vec3 e = gatherIrradiance(mesh, scene, ones, {3.1, 1.3, 2.7}, n, 16);
        EXPECT_NEAR(e.x, 1.0, 1e-6);
    }
}

TEST(ProbeAccuracy, ClosedRoomFurnaceMatchesTheAnalyticAverage) {
    // Closed room, albedo 0.5, direct irradiance 1 W/m^2 on every vertex: the exact radiosity
    // is rho e_d / (1 - rho) = 1 everywhere, so every probe must read irradiance 1 facing
    // anywhere (radiance 1 / pi from the whole sphere). What is left is MRT's basis and
    // interface discretization (k = 64, depth 1: light crosses the room's one interface).
    const Level level = test::closedRoom(0.5);
    const LevelMesh mesh(level, 4);
    const std::vector<Vec3> direct(mesh.vertices().size(), Vec3{1, 1, 1});
    MrtSettings mrt;
    mrt.depth = 1;
    mrt.k = 64;
    mrt.tolerance = 1e-6;
    const MrtSolver solver(level, mesh, cacheFor(4), mrt);
    LightProbes probes(level, mesh, cacheFor(4), mrt);
    probes.update(solver.relight(direct), direct);
    double worst = 0, sum = 0;
    int count = 0;
    for (int i = 0; i < probes.probeCount(); ++i)
        for (const Vec3& n : kAxisNormals) {
            const double e = probes.irradiance(probes.probePosition(i), n)->x;
            worst = std::max(worst, std::abs(e - 1));
            sum += e;
            ++count;
        }
    std::printf("furnace: mean %.4f, worst |E - 1| %.4f\n", sum / count, worst);
    EXPECT_NEAR(sum / count, 1.0, 0.02);
    EXPECT_LT(worst, 0.05);
}

TEST(ProbeAccuracy, ClosedRoomMatchesTheReference) {
    const Level level = test::closedRoom(0.5);
    const auto s = prepare(level, 4, MrtSettings{});
    const ProbeError atProbes = measure(*s, probeCentres(*s->probes), 32);
    const ProbeError scattered = measure(*s, scatteredCellPoints(level, 20), 32);
    std::printf("closed room (resolution 4):\n");
    print("at probe centres", atProbes);
    print("at scattered points", scattered);
    EXPECT_LT(atProbes.relRmse, 0.06);
    EXPECT_LT(std::abs(atProbes.meanBias), 0.04);
    EXPECT_LT(scattered.relRmse, 0.10);
}

TEST(ProbeAccuracy, SmallMazeMatchesTheReference) {
    const Level level = test::smallMaze();
    const auto s = prepare(level, 4, MrtSettings{});
    const ProbeError atProbes = measure(*s, probeCentres(*s->probes), 32);
    const ProbeError scattered = measure(*s, scatteredCellPoints(level, 20), 32);
    std::printf("small maze (resolution 4):\n");
    print("at probe centres", atProbes);
    print("at scattered points", scattered);
    EXPECT_LT(atProbes.relRmse, 0.10);
    EXPECT_LT(std::abs(atProbes.meanBias), 0.06);
    EXPECT_LT(scattered.relRmse, 0.15);
}

TEST(ProbeAccuracy, SampleLevels) {
    // The aim: <= 10 % between probes on the sample mazes, at the default grid (4).
    // The same MRT solution through the coarser grid 3 and with the cell's direct light
    // through the basis (ProbeDirect::Basis) are measured beside it.
    for (const char* name : {"default.json", "maze8.json"}) {
        const auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/" + name);
        ASSERT_TRUE(level) << level.error();
        const auto start = std::chrono::steady_clock::now();
        const auto s = prepare(*level, kDefaultResolution, MrtSettings{});
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("%s (resolution %d, %d cells, %d probes; reference + MRT %.1f s):\n", name,
                    kDefaultResolution, static_cast<int>(level->cells.size()),
                    s->probes->probeCount(), seconds);
        // The reference is gathered once per point set; every probe set below reads it.
        const ProbeSamples centres =
            gatherProbeSamples(s->ref.mesh, *s->scene, s->radiosity, probeCentres(*s->probes), 64);
        const ProbeSamples scatteredAt = gatherProbeSamples(
            s->ref.mesh, *s->scene, s->radiosity, scatteredCellPoints(*level, 20), 64);
        const ProbeError atProbes = compareProbes(*s->probes, centres);
        const ProbeError scattered = compareProbes(*s->probes, scatteredAt);
        print("at probe centres", atProbes);
        print("at scattered points", scattered);
        EXPECT_LT(atProbes.relRmse, 0.06) << name;
        EXPECT_LT(scattered.relRmse, 0.10) << name;
        EXPECT_LT(std::abs(scattered.meanBias), 0.02) << name;
        ProbeSettings three;
        three.grid = 3;
        LightProbes grid3(*level, s->ref.mesh, cacheFor(kDefaultResolution), MrtSettings{}, three);
        grid3.update(s->mrt, s->ref.direct);
        print("grid 3, at scattered points", compareProbes(grid3, scatteredAt));
        // The cell's own reflected direct light through the basis (CEDEC's probes), at the
        // same grid-4 centres. Measured: 0.072 / 0.099 at the centres, 0.097 / 0.118
        // scattered (default / maze8), against 0.028 / 0.049 and 0.064 / 0.084 exact. The
        // bounds leave a fifth for another machine's rounding; exact stays the default.
        ProbeSettings basis;
        basis.direct = ProbeDirect::Basis;
        LightProbes viaBasis(*level, s->ref.mesh, cacheFor(kDefaultResolution), MrtSettings{},
                             basis);
        viaBasis.update(s->mrt, s->ref.direct);
        const ProbeError basisAt = compareProbes(viaBasis, centres);
        const ProbeError basisScattered = compareProbes(viaBasis, scatteredAt);
        print("direct via basis, at centres", basisAt);
        print("direct via basis, scattered", basisScattered);
        EXPECT_LT(basisAt.relRmse, 0.12) << name;
        EXPECT_LT(basisScattered.relRmse, 0.14) << name;
        EXPECT_GT(basisAt.relRmse, atProbes.relRmse) << name; // the basis loses the hot spots
        const LightingError vertices =
            compareLighting(s->ref.mesh, s->mrt.indirect, s->ref.solution.indirect);
        std::printf("  (MRT vertex indirect: rel_rmse %.4f, mean_bias %+.4f)\n", vertices.relRmse,
                    vertices.meanBias);
    }
}
