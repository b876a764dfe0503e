// Runtime kernels on the sample levels: a full MRT relight (project, propagate, reconstruct)
// and each stage alone, plus direct light at the vertices for comparison.
//   mrt_kernels_bench --benchmark_min_time=0.2 [--benchmark_filter=maze16]
// The module cache comes from $MRT_CACHE_DIR (else the per-user cache) and is computed on
// first use.
#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/transport/CellVisibility.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"
#include "mrt/util/ParallelFor.h"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

using namespace mrt;

namespace {

/// A loaded level with its mesh, scene, direct light and cache, built once per level.
struct Scene {
    Level level;
    std::unique_ptr<LevelMesh> mesh;
    std::unique_ptr<RayScene> rays;
    std::vector<Vec3> direct;
    std::vector<std::uint8_t> litCells; ///< cells a light can reach, as the Relighter passes
    std::unique_ptr<ModuleCache> cache;
};

Scene& sceneFor(const std::string& name) {
    static std::map<std::string, std::unique_ptr<Scene>> scenes;
    auto& s = scenes[name];
    if (!s) {
        s = std::make_unique<Scene>();
        auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/" + name + ".json");
        if (!level) {
            std::fprintf(stderr, "%s\n", level.error().c_str());
            std::exit(1);
        }
        s->level = *level;
        s->mesh = std::make_unique<LevelMesh>(s->level, kDefaultResolution);
        s->rays = std::make_unique<RayScene>(*s->mesh);
        s->direct = computeDirectIrradiance(*s->mesh, *s->rays, s->level.lights);
        const CellVisibility visibility(s->mesh->grid());
        s->litCells.assign(s->level.cells.size(), 0);
        for (const Light& light : s->level.lights)
            for (int c : cellsLitBy(light, s->mesh->grid(), visibility, s->level.cellSize))
                s->litCells[static_cast<std::size_t>(c)] = 1;
        PrecomputeSettings settings;
        settings.cellSize = s->level.cellSize;
        s->cache = std::make_unique<ModuleCache>(defaultCacheDirectory(), settings);
    }
    return *s;
}

void relight(benchmark::State& state, const std::string& name, int depth, int k,
             Precision reconstruct = Precision::Float32, Precision project = Precision::Float32,
             int threads = 0, double bounceTolerance = 1e-3) {
    Scene& s = sceneFor(name);
    setWorkerThreadCount(threads); // 0: every core
    MrtSettings settings;
    settings.depth = depth;
    settings.k = k;
    settings.reconstruct = reconstruct;
    settings.project = project;
    settings.tolerance = bounceTolerance;
    const MrtSolver solver(s.level, *s.mesh, *s.cache, settings);
    MrtTimings sum;
    int iterations = 0;
    std::vector<Vec3> storage;
    for (auto _ : state) {
        // A full relight as the simulation plan runs it for a level without dynamic objects
        // (the sample levels have none): three channels, no state kept for probes, the cells
        // no light reaches known to be dark, and the last answer's vertex vector reused, as
        // the Relighter lends it (a new one each time timed its page faults: 0.3-0.4 ms of
        // maze16's relight).
        MrtResult r = solver.relight(s.direct, false, !s.level.objects.empty(), &s.litCells,
                                     std::move(storage));
        benchmark::DoNotOptimize(r.indirect.data());
        storage = std::move(r.indirect);
        sum.project += r.timings.project;
        sum.propagate += r.timings.propagate;
        sum.reconstruct += r.timings.reconstruct;
        iterations = r.iterations;
    }
    const double runs = static_cast<double>(state.iterations());
    state.counters["modules"] = static_cast<double>(s.level.cells.size());
    state.counters["vertices"] = static_cast<double>(s.mesh->vertices().size());
    state.counters["bounces"] = iterations;
    state.counters["project_ms"] = sum.project / runs;
    state.counters["propagate_ms"] = sum.propagate / runs;
    state.counters["reconstruct_ms"] = sum.reconstruct / runs;
    setWorkerThreadCount(0);
}

void directLight(benchmark::State& state, const std::string& name) {
    Scene& s = sceneFor(name);
    for (auto _ : state) {
        auto d = computeDirectIrradiance(*s.mesh, *s.rays, s.level.lights);
        benchmark::DoNotOptimize(d.data());
    }
    state.counters["lights"] = static_cast<double>(s.level.lights.size());
}

} // namespace

BENCHMARK_CAPTURE(relight, default_d2_k16, "default", 2, 16)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, teaser_d1_k16, "teaser", 1, 16)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, teaser_d2_k16, "teaser", 2, 16)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, cedec_scale_d1_k22, "cedec_scale", 1, 22)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, cedec_scale_d2_k22, "cedec_scale", 2, 22)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, cedec_scale_d2_k22_bf16, "cedec_scale", 2, 22, Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, cedec_scale_d2_k22_1thread, "cedec_scale", 2, 22, Precision::Float32,
                  Precision::Float32, 1)
    ->Unit(benchmark::kMicrosecond);
// "bf16both": the projection in bfloat16 too (MrtSettings::project).
BENCHMARK_CAPTURE(relight, cedec_scale_d1_k22_bf16both, "cedec_scale", 1, 22, Precision::BFloat16,
                  Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
// "fast": the bench's fast end, bf16both with the bounce loop stopped at 1e-2 (and its tail).
BENCHMARK_CAPTURE(relight, cedec_scale_d1_k22_fast, "cedec_scale", 1, 22, Precision::BFloat16,
                  Precision::BFloat16, 0, 1e-2)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, cedec_scale_d2_k22_bf16both, "cedec_scale", 2, 22, Precision::BFloat16,
                  Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze16_d0_k16, "maze16", 0, 16)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze16_d1_k16, "maze16", 1, 16)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze16_d2_k16, "maze16", 2, 16)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze16_d1_k16_bf16, "maze16", 1, 16, Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze16_d2_k16_bf16, "maze16", 2, 16, Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze16_d1_k16_bf16both, "maze16", 1, 16, Precision::BFloat16,
                  Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze16_d1_k16_fast, "maze16", 1, 16, Precision::BFloat16,
                  Precision::BFloat16, 0, 1e-2)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze16_d2_k16_bf16both, "maze16", 2, 16, Precision::BFloat16,
                  Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
// One worker thread: what the second core buys each stage.
BENCHMARK_CAPTURE(relight, maze16_d2_k16_1thread, "maze16", 2, 16, Precision::Float32,
                  Precision::Float32, 1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze32_d2_k16, "maze32", 2, 16)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze32_d2_k16_bf16, "maze32", 2, 16, Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(relight, maze32_d2_k16_bf16both, "maze32", 2, 16, Precision::BFloat16,
                  Precision::BFloat16)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(directLight, maze16, "maze16")->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
