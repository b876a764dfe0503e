// Probe irradiance against the reference: the reference solve's radiosity gathered with
// Embree rays (RadianceGather.h) at the same points and normals (+-X, +-Y, +-Z).
//
// The sample levels (levels/default.json, levels/maze8.json at resolution 8) take a few
// seconds of reference solve each (SampleLevels).
#include "TestLevels.h"

#include "mrt/level/LevelIO.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/LightingError.h"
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

const Vec3 kNormals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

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

/// Probe irradiance against the gathered reference over sample points and the six normals:
/// all three relative to the mean reference value (as LightingError).
struct ProbeError {
    double relRmse = 0, relMeanAbs = 0, meanBias = 0, referenceMean = 0;
    int samples = 0;
};

ProbeError compare(const std::vector<Vec3>& probe, const std::vector<Vec3>& reference) {
    ProbeError e;
    double sq = 0, abs = 0, bias = 0, ref = 0;
    for (std::size_t i = 0; i < probe.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double d = probe[i][c] - reference[i][c];
            sq += d * d;
            abs += std::abs(d);
            bias += d;
            ref += reference[i][c];
        }
    const double n = 3.0 * probe.size();
    e.referenceMean = ref / n;
    e.relRmse = std::sqrt(sq / n) / e.referenceMean;
    e.relMeanAbs = abs / n / e.referenceMean;
    e.meanBias = bias / n / e.referenceMean;
    return e;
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

/// Probe and reference irradiance at `points` x the six normals.
ProbeError measure(const Setup& s, const std::vector<Vec3>& points, int raysPerAxis) {
    std::vector<Vec3> probe(points.size() * 6), reference(points.size() * 6);
    parallelFor(points.size(), 4, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
            for (int n = 0; n < 6; ++n) {
                probe[i * 6 + n] = *s.probes->irradiance(points[i], kNormals[n]);
                reference[i * 6 + n] = gatherIrradiance(s.ref.mesh, *s.scene, s.radiosity,
                                                        points[i], kNormals[n], raysPerAxis);
            }
    });
    ProbeError e = compare(probe, reference);
    e.samples = static_cast<int>(points.size());
    return e;
}

std::vector<Vec3> probeCentres(const LightProbes& p) {
    std::vector<Vec3> out;
    for (int i = 0; i < p.probeCount(); ++i)
        out.push_back(p.probePosition(i));
    return out;
}

/// `perCell` points per cell, deterministic, anywhere in [5%, 95%] of the cell.
std::vector<Vec3> scatteredPoints(const Level& level, int perCell) {
    std::vector<Vec3> out;
    std::uint32_t state = 12345;
    auto next = [&] {
        state = state * 1664525u + 1013904223u;
        return 0.05 + 0.9 * (state >> 8) / double(1u << 24);
    };
    const double s = level.cellSize;
    for (const Cell& c : level.cells)
        for (int i = 0; i < perCell; ++i) {
            const double x = next(), y = next(), z = next();
            out.push_back({(c.x + x) * s, y * s, (c.z + z) * s});
        }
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
    for (const Vec3& n : kNormals) {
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
        for (const Vec3& n : kNormals) {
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
    const ProbeError scattered = measure(*s, scatteredPoints(level, 20), 32);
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
    const ProbeError scattered = measure(*s, scatteredPoints(level, 20), 32);
    std::printf("small maze (resolution 4):\n");
    print("at probe centres", atProbes);
    print("at scattered points", scattered);
    EXPECT_LT(atProbes.relRmse, 0.10);
    EXPECT_LT(std::abs(atProbes.meanBias), 0.06);
    EXPECT_LT(scattered.relRmse, 0.15);
}

TEST(ProbeAccuracy, SampleLevels) {
    // The aim: <= 10 % between probes on the sample mazes, at the default grid (4).
    // The same MRT solution through the coarser grid 3 is printed beside it.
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
        const std::vector<Vec3> scatteredAt = scatteredPoints(*level, 20);
        const ProbeError atProbes = measure(*s, probeCentres(*s->probes), 64);
        const ProbeError scattered = measure(*s, scatteredAt, 64);
        print("at probe centres", atProbes);
        print("at scattered points", scattered);
        EXPECT_LT(atProbes.relRmse, 0.06) << name;
        EXPECT_LT(scattered.relRmse, 0.10) << name;
        EXPECT_LT(std::abs(scattered.meanBias), 0.02) << name;
        ProbeSettings three;
        three.grid = 3;
        s->probes = std::make_unique<LightProbes>(*level, s->ref.mesh,
                                                  cacheFor(kDefaultResolution), MrtSettings{}, three);
        s->probes->update(s->mrt, s->ref.direct);
        print("grid 3, at scattered points", measure(*s, scatteredAt, 64));
        const LightingError vertices =
            compareLighting(s->ref.mesh, s->mrt.indirect, s->ref.solution.indirect);
        std::printf("  (MRT vertex indirect: rel_rmse %.4f, mean_bias %+.4f)\n", vertices.relRmse,
                    vertices.meanBias);
    }
}
