// Light probe update (LightProbes::update) after an MRT relight, and a probe lookup.
//   probe_bench --benchmark_min_time=0.2 [--benchmark_repetitions=5]
// Per level with 1 and 2 worker threads; us_per_500_probes scales the time per update to 500
// probes. Levels: the first 8 cells of maze8 at grid 4 (512 probes: the "500 probes" target),
// its first 19 at grid 3 (513), all of maze8 (64 cells) and maze16 (256); the first two
// also with ProbeDirect::Basis, and the first with the state read in bfloat16 (as with
// MrtSettings::reconstruct bf16); cedec_scale itself at grids 2 and 3 through the basis. The
// module cache comes from $MRT_CACHE_DIR (else the per-user cache) and is computed on first
// use.
#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"
#include "mrt/util/ParallelFor.h"

#include <benchmark/benchmark.h>

#include <map>
#include <tuple>
#include <memory>

using namespace mrt;

namespace {

/// A level with its mesh, direct light, one MRT relight and its probes, built once.
struct Scene {
    Level level;
    std::unique_ptr<LevelMesh> mesh;
    std::vector<Vec3> direct;
    std::unique_ptr<ModuleCache> cache;
    MrtResult result;
    std::unique_ptr<LightProbes> probes;
};

Scene& sceneFor(const std::string& name, int cells, int grid,
                ProbeDirect direct = ProbeDirect::Exact,
                Precision reconstruct = Precision::Float32) {
    static std::map<std::tuple<std::string, int, int, ProbeDirect, Precision>,
                    std::unique_ptr<Scene>>
        scenes;
    auto& s = scenes[{name, cells, grid, direct, reconstruct}];
    if (!s) {
        s = std::make_unique<Scene>();
        auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/" + name + ".json");
        if (!level) {
            std::fprintf(stderr, "%s\n", level.error().c_str());
            std::exit(1);
        }
        s->level = *level;
        if (cells > 0 && cells < static_cast<int>(s->level.cells.size()))
            s->level.cells.resize(static_cast<std::size_t>(cells));
        s->mesh = std::make_unique<LevelMesh>(s->level, kDefaultResolution);
        const RayScene rays(*s->mesh);
        s->direct = computeDirectIrradiance(*s->mesh, rays, s->level.lights);
        PrecomputeSettings settings;
        settings.cellSize = s->level.cellSize;
        s->cache = std::make_unique<ModuleCache>(defaultCacheDirectory(), settings);
        MrtSettings mrt;
        mrt.reconstruct = reconstruct;
        const MrtSolver solver(s->level, *s->mesh, *s->cache, mrt);
        s->result = solver.relight(s->direct);
        ProbeSettings probes;
        probes.grid = grid;
        probes.direct = direct;
        s->probes = std::make_unique<LightProbes>(s->level, *s->mesh, *s->cache, mrt, probes);
    }
    return *s;
}

void update(benchmark::State& state, const std::string& name, int cells, int grid,
            ProbeDirect direct = ProbeDirect::Exact, Precision reconstruct = Precision::Float32) {
    Scene& s = sceneFor(name, cells, grid, direct, reconstruct);
    setWorkerThreadCount(static_cast<int>(state.range(0)));
    for (auto _ : state) {
        s.probes->update(s.result, s.direct);
        benchmark::DoNotOptimize(s.probes->shData().data());
    }
    state.counters["probes"] = s.probes->probeCount();
    state.counters["threads"] = workerThreadCount();
    setWorkerThreadCount(0);
    // Time per update scaled to 500 probes, microseconds.
    state.counters["us_per_500_probes"] = benchmark::Counter(
        s.probes->probeCount() / 500e6,
        benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void lookup(benchmark::State& state) {
    Scene& s = sceneFor("maze8", 0, ProbeSettings{}.grid);
    s.probes->update(s.result, s.direct);
    std::size_t i = 0;
    for (auto _ : state) {
        const int probe = static_cast<int>(i++ % static_cast<std::size_t>(s.probes->probeCount()));
        const Vec3 p = s.probes->probePosition(probe) + Vec3{0.3, 0.2, 0.1};
        benchmark::DoNotOptimize(s.probes->irradiance(p, {0, 1, 0}));
    }
}

} // namespace

// Argument: worker threads (the caller included). Captures: level, cells kept (0: all), grid.
BENCHMARK_CAPTURE(update, maze8_first8_grid4, std::string("maze8"), 8, 4)
    ->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, maze8_first19_grid3, std::string("maze8"), 19, 3)
    ->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
// The same two with the cell's reflected direct light through the basis (ProbeDirect::Basis).
BENCHMARK_CAPTURE(update, maze8_first8_grid4_basis, std::string("maze8"), 8, 4, ProbeDirect::Basis)
    ->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, maze8_first19_grid3_basis, std::string("maze8"), 19, 3, ProbeDirect::Basis)
    ->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
// ... and with the state read in bfloat16 (MrtSettings::reconstruct, as the fast end runs).
BENCHMARK_CAPTURE(update, maze8_first8_grid4_basis_bf16, std::string("maze8"), 8, 4,
                  ProbeDirect::Basis, Precision::BFloat16)
    ->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, maze8_first8_grid4_bf16, std::string("maze8"), 8, 4, ProbeDirect::Exact,
                  Precision::BFloat16)
    ->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
// The CEDEC demo's own scale: cedec_scale (36 cells, 10 854 vertices) at grid 2 (288 probes)
// and 3 (972), the 500 between them; through the basis, in float and in bfloat16.
BENCHMARK_CAPTURE(update, cedec_scale_grid2_basis, std::string("cedec_scale"), 0, 2,
                  ProbeDirect::Basis)
    ->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, cedec_scale_grid3_basis, std::string("cedec_scale"), 0, 3,
                  ProbeDirect::Basis)
    ->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, cedec_scale_grid2_basis_bf16, std::string("cedec_scale"), 0, 2,
                  ProbeDirect::Basis, Precision::BFloat16)
    ->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, cedec_scale_grid3_basis_bf16, std::string("cedec_scale"), 0, 3,
                  ProbeDirect::Basis, Precision::BFloat16)
    ->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, maze8_grid4, std::string("maze8"), 0, 4)
    ->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, maze8_grid3, std::string("maze8"), 0, 3)
    ->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, maze16_grid4, std::string("maze16"), 0, 4)
    ->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(lookup)->Unit(benchmark::kNanosecond);

BENCHMARK_MAIN();
