// mrt bench: what accuracy costs in time, measured side by side in one run.
#include "BenchSkips.h"
#include "CacheFlags.h"
#include "Commands.h"
#include "ExitCode.h"
#include "ProgressBar.h"

#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/LightingError.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/runtime/ProbeError.h"
#include "mrt/runtime/Relighter.h"
#include "mrt/transport/CellVisibility.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"
#include "mrt/transport/ReferenceSolver.h"
#include "mrt/transport/TransferMatrix.h"
#include "mrt/util/AtomicFile.h"
#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <tuple>
#include <random>
#include <sstream>

namespace mrt::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// Median and 10th / 90th percentiles of a sample.
struct Spread {
    double median = 0, p10 = 0, p90 = 0;
};

Spread spreadOf(std::vector<double> v) {
    if (v.empty())
        return {};
    std::sort(v.begin(), v.end());
    auto at = [&](double q) { return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)]; };
    return {at(0.5), at(0.1), at(0.9)};
}

/// A level meshed at one resolution, with direct light and (optionally) its reference.
struct Prepared {
    std::string name;
    Level level;
    std::unique_ptr<LevelMesh> mesh;
    std::vector<Vec3> direct;
    /// Per cell, 1 where a light can reach (cellsLitBy): what the direct-light stage hands the
    /// solver in the Relighter, so that cells no light reaches are not read.
    std::vector<std::uint8_t> litCells;
    std::vector<Vec3> reference; ///< empty when not computed
    /// With the reference: points scattered through the cells and the reference irradiance
    /// there, what the light probes are checked against.
    ProbeSamples probeSamples;
    double referenceMs = 0;
    double directMs = 0;
};

/// Probe samples per cell, and rays per axis of their reference gather (1 024 rays): the
/// gather's own noise is then well under the probes' error (SampleLevels in
/// probe_accuracy_test uses 20 points and 64^2 rays).
constexpr int kProbePointsPerCell = 8, kProbeGatherRays = 32;

Prepared prepare(const std::string& name, const Level& level, int resolution, bool reference) {
    Prepared p;
    p.name = name;
    p.level = level;
    p.mesh = std::make_unique<LevelMesh>(level, resolution);
    RayScene scene(*p.mesh);
    auto t = Clock::now();
    p.direct = computeDirectIrradiance(*p.mesh, scene, level.lights);
    p.directMs = msSince(t);
    const CellVisibility visibility(p.mesh->grid());
    p.litCells.assign(level.cells.size(), 0);
    for (const Light& light : level.lights)
        for (int c : cellsLitBy(light, p.mesh->grid(), visibility, level.cellSize))
            p.litCells[static_cast<std::size_t>(c)] = 1;
    if (reference) {
        t = Clock::now();
        TransferMatrix transfer(*p.mesh, scene);
        std::vector<Vec3> albedo;
        for (const auto& v : p.mesh->vertices())
            albedo.push_back(v.albedo);
        ReferenceSettings rs;
        rs.tolerance = 1e-5;
        p.reference = solveReference(transfer, albedo, p.direct, rs).indirect;
        p.referenceMs = msSince(t);
        std::vector<Vec3> radiosity(albedo.size());
        for (std::size_t i = 0; i < albedo.size(); ++i)
            radiosity[i] = albedo[i] * (p.direct[i] + p.reference[i]);
        p.probeSamples = gatherProbeSamples(*p.mesh, scene, radiosity,
                                            scatteredCellPoints(level, kProbePointsPerCell),
                                            kProbeGatherRays);
    }
    return p;
}

/// A random perfect maze of w x d modules (depth-first carving, fixed seed) with one point
/// light per 16 cells: the layouts of the scaling runs.
Level randomMaze(int w, int d, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<SideSet> open(static_cast<std::size_t>(w) * d);
    std::vector<bool> seen(open.size(), false);
    std::vector<int> stack{0};
    seen[0] = true;
    while (!stack.empty()) {
        const int c = stack.back();
        const int x = c % w, z = c / w;
        std::vector<Side> options;
        for (Side s : kAllSides) {
            const auto step = sideStep(s);
            const int nx = x + step[0], nz = z + step[1];
            if (nx >= 0 && nz >= 0 && nx < w && nz < d && !seen[nz * w + nx])
                options.push_back(s);
        }
        if (options.empty()) {
            stack.pop_back();
            continue;
        }
        const Side s = options[rng() % options.size()];
        const auto step = sideStep(s);
        const int n = (z + step[1]) * w + x + step[0];
        open[c].add(s);
        open[n].add(oppositeSide(s));
        seen[n] = true;
        stack.push_back(n);
    }
    Level level;
    level.name = "bench maze";
    for (int i = 0; i < w * d; ++i) {
        SideSet want = open[i];
        if (want.count() == 0)
            want.add(Side::North); // a 1x1 maze: a dead end
        // Find the type and rotation with exactly these open sides.
        bool placed = false;
        for (ModuleType t : kAllModuleTypes)
            for (int r = 0; r < 360 && !placed; r += 90)
                if (openSides(t, r) == want) {
                    Cell cell;
                    cell.x = i % w;
                    cell.z = i / w;
                    cell.module = t;
                    cell.rotation = r;
                    level.cells.push_back(cell);
                    placed = true;
                }
    }
    std::uniform_real_distribution<double> u(0.15, 0.85);
    const int lights = std::max(1, w * d / 16);
    for (int l = 0; l < lights; ++l) {
        const Cell& c = level.cells[rng() % level.cells.size()];
        Light light;
        light.position = {(c.x + u(rng)) * level.cellSize, u(rng) * level.cellSize,
                          (c.z + u(rng)) * level.cellSize};
        light.intensity = {20, 18, 15};
        level.lights.push_back(light);
    }
    return level;
}

/// The light probes of one configuration (default grid) in one ProbeDirect mode.
struct MeasuredProbes {
    Spread update;    ///< LightProbes::update after the relight, ms
    ProbeError error; ///< against the reference at the level's probe samples
};

/// One measured configuration of the runtime.
struct Measured {
    Spread project, propagate, reconstruct, total;
    int iterations = 0;
    LightingError error;
    bool hasError = false; ///< the level has a reference at this resolution
    MrtSolver::Work work;
    double buildMs = 0;
    std::array<MeasuredProbes, 2> probes; ///< ProbeDirect::Exact, ::Basis (with the reference)
};

/// Medians and spread of `repeats` probe updates from `state` (one more first, a warm-up).
Spread timeProbeUpdates(LightProbes& probes, const MrtResult& state,
                        const std::vector<Vec3>& direct, int repeats) {
    std::vector<double> ms;
    for (int r = 0; r < repeats + 1; ++r) {
        probes.update(state, direct);
        if (r > 0)
            ms.push_back(probes.lastUpdateMs());
    }
    return spreadOf(ms);
}

Measured measure(const Prepared& p, ModuleCache& cache, const MrtSettings& settings,
                 int repeats, int probeRepeats) {
    Measured m;
    auto t = Clock::now();
    const MrtSolver solver(p.level, *p.mesh, cache, settings);
    m.buildMs = msSince(t);
    std::vector<double> pr, pg, rc, tot;
    MrtResult last;
    for (int r = 0; r < repeats + 1; ++r) {
        t = Clock::now();
        // What a relight needs when there are no dynamic objects: no state kept for probes.
        // As in the Relighter, the last answer's vertex vector is reused and the cells no
        // light reaches are known to be dark.
        MrtResult result = solver.relight(p.direct, false, !p.level.objects.empty(),
                                          &p.litCells, std::move(last.indirect));
        const double ms = msSince(t);
        if (r == 0) { // warm-up
            last = std::move(result);
            continue;
        }
        pr.push_back(result.timings.project);
        pg.push_back(result.timings.propagate);
        rc.push_back(result.timings.reconstruct);
        tot.push_back(ms);
        last = std::move(result);
    }
    m.project = spreadOf(pr);
    m.propagate = spreadOf(pg);
    m.reconstruct = spreadOf(rc);
    m.total = spreadOf(tot);
    m.iterations = last.iterations;
    m.work = solver.work(last.iterations);
    m.work.project = last.projectFlops; // the columns with direct light, as run
    if (!p.reference.empty()) {
        m.error = compareLighting(*p.mesh, last.indirect, p.reference);
        m.hasError = true;
        // The probes of the configuration, both ways of seeing the cell's direct light, from
        // the last answer with the state probes read (what a level with objects keeps).
        const MrtResult state = solver.relight(p.direct, false, true, &p.litCells);
        for (ProbeDirect direct : {ProbeDirect::Exact, ProbeDirect::Basis}) {
            ProbeSettings ps;
            ps.direct = direct;
            LightProbes probes(p.level, *p.mesh, cache, settings, ps);
            MeasuredProbes& out = m.probes[static_cast<int>(direct)];
            out.update = timeProbeUpdates(probes, state, p.direct, probeRepeats);
            out.error = compareProbes(probes, p.probeSamples);
        }
    }
    return m;
}

/// The GI update at the scale of the CEDEC 2012 demo (issue 8's target: about 10 800
/// vertices, k 22, 500 probes): one relight and the probes' update through the basis (as
/// CEDEC's probes read basis coefficients), in the relight's precision. cedec_scale has 36
/// cells, so grid 2 gives 288 probes and grid 3 972: the 500 lie between, and the update at
/// 500 is interpolated linearly in the probe count (an update is one product per variant
/// whose height is the cell's probes: its time grows with them).
struct CedecScale {
    std::string name; ///< "defaults" or "fast"
    MrtSettings settings;
    Spread relight;
    std::array<Spread, 2> probes; ///< grid 2, grid 3
    std::array<int, 2> probeCount{};
    double probesAt500() const {
        const double t = (500.0 - probeCount[0]) / (probeCount[1] - probeCount[0]);
        return probes[0].median + t * (probes[1].median - probes[0].median);
    }
};

CedecScale measureCedecScale(const Prepared& p, ModuleCache& cache, const std::string& name,
                             const MrtSettings& settings, int repeats) {
    CedecScale out{name, settings, {}, {}, {}};
    const MrtSolver solver(p.level, *p.mesh, cache, settings);
    std::vector<double> ms;
    MrtResult last;
    for (int r = 0; r < repeats + 1; ++r) { // as measure(): the first is a warm-up
        const auto t = Clock::now();
        MrtResult result = solver.relight(p.direct, false, !p.level.objects.empty(), &p.litCells,
                                          std::move(last.indirect));
        if (r > 0)
            ms.push_back(msSince(t));
        last = std::move(result);
    }
    out.relight = spreadOf(ms);
    const MrtResult state = solver.relight(p.direct, false, true, &p.litCells);
    for (int g = 0; g < 2; ++g) {
        ProbeSettings ps;
        ps.grid = 2 + g;
        ps.direct = ProbeDirect::Basis;
        LightProbes probes(p.level, *p.mesh, cache, settings, ps);
        out.probeCount[g] = probes.probeCount();
        out.probes[g] = timeProbeUpdates(probes, state, p.direct, repeats);
    }
    return out;
}

/// The machine's limits on all worker threads: FMA-bound loops on registers and a streaming
/// read of 512 MiB. Two FMA peaks: 8-wide (AVX2, the reference loop the targets were set
/// with) and the width the runtime's kernels are built for (Lanes16: one AVX-512 register
/// where the build has it, two AVX2 ones elsewhere). On an AVX-512 core the second is about
/// twice the first (455 against 220 GFLOP/s on this VM), and the fractions of peak are
/// against it: against the 8-wide loop they would flatter the kernels twofold.
struct Peak {
    double gflops = 0;     ///< at the kernels' width: what fractions of peak are against
    double gflopsAvx2 = 0; ///< 8-wide
    int kernelLanes = 8;   ///< floats per register in the kernels' build
    double gbPerS = 0;
};

/// FMA throughput on `threads` threads with Lanes floats per vector: twelve independent
/// accumulators per thread, enough to cover the FMA latency on both pipes of a core.
template <typename Vector, int Lanes>
double fmaPeak(int threads) {
    constexpr int kAccumulators = 12;
    const long iterations = 160'000'000 / Lanes;
    std::vector<float> sink(threads);
    const auto t = Clock::now();
    parallelFor(threads, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            Vector acc[kAccumulators], mul, add;
            for (int a = 0; a < kAccumulators; ++a)
                for (int l = 0; l < Lanes; ++l)
                    acc[a][l] = 1.0f + 0.001f * a;
            for (int l = 0; l < Lanes; ++l) {
                mul[l] = 0.999999f;
                add[l] = 1e-7f;
            }
            for (long it = 0; it < iterations; ++it) {
                #pragma GCC unroll 12
                for (int a = 0; a < kAccumulators; ++a)
                    acc[a] = acc[a] * mul + add;
            }
            float s = 0;
            for (int a = 0; a < kAccumulators; ++a)
                for (int l = 0; l < Lanes; ++l)
                    s += acc[a][l];
            sink[i] = s;
        }
    });
    const double seconds = msSince(t) / 1000;
    if (sink[0] == 12345.f) // keeps the sums alive
        std::printf(" ");
    return threads * iterations * double(kAccumulators) * Lanes * 2 / seconds / 1e9;
}

Peak measurePeak() {
    typedef float v8 __attribute__((vector_size(32)));
    typedef float v16 __attribute__((vector_size(64)));
    const int threads = workerThreadCount();
    Peak peak;
    // Best of three: a neighbour's burst on the shared VM only ever lowers a run.
    for (int rep = 0; rep < 3; ++rep) {
        peak.gflopsAvx2 = std::max(peak.gflopsAvx2, fmaPeak<v8, 8>(threads));
#if defined(__AVX512F__)
        peak.gflops = std::max(peak.gflops, fmaPeak<v16, 16>(threads));
        peak.kernelLanes = 16;
#else
        peak.gflops = peak.gflopsAvx2;
#endif
    }
    {
        const std::size_t n = (512ull << 20) / sizeof(float);
        std::vector<float> data(n, 1.0f);
        std::vector<double> sums(threads);
        double best = 0;
        for (int rep = 0; rep < 3; ++rep) {
            const auto t = Clock::now();
            parallelFor(threads, 1, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) {
                    // Eight 8-wide sums: scalar sums in order would measure the latency of
                    // additions (about 10 GB/s here), not the memory.
                    const std::size_t lo = n / 8 * i / threads, hi = n / 8 * (i + 1) / threads;
                    v8 sum[8] = {};
                    for (std::size_t j = lo; j + 7 < hi; j += 8)
                        for (int a = 0; a < 8; ++a) {
                            v8 v;
                            std::memcpy(&v, data.data() + 8 * (j + a), sizeof v);
                            sum[a] += v;
                        }
                    float total = 0;
                    for (int a = 0; a < 8; ++a)
                        for (int l = 0; l < 8; ++l)
                            total += sum[a][l];
                    sums[i] = total;
                }
            });
            best = std::max(best, n * sizeof(float) / (msSince(t) / 1000) / 1e9);
        }
        peak.gbPerS = best;
    }
    return peak;
}

/// A CSV file written at the end, atomically.
class Csv {
public:
    explicit Csv(std::string header) {
        m_text << header << "\n";
        std::istringstream names(header);
        for (std::string name; std::getline(names, name, ',');)
            m_columns.push_back(name);
    }
    /// gnuplot's name for the column headed `name` ("$12"): the plots find their columns
    /// by name, so a column added to the CSV cannot shift what they draw.
    std::string column(const std::string& name) const {
        const auto it = std::find(m_columns.begin(), m_columns.end(), name);
        MRT_CHECK(it != m_columns.end(), "no CSV column %s", name.c_str());
        return "$" + std::to_string(it - m_columns.begin() + 1);
    }
    template <typename... T> void row(const T&... values) { rowThen({}, values...); }
    /// One row: the values, then each of `more` as a field of its own (the latency rows'
    /// stage columns, as many as the stages).
    template <typename... T>
    void rowThen(const std::vector<std::string>& more, const T&... values) {
        bool first = true;
        ((m_text << (first ? "" : ",") << field(values), first = false), ...);
        for (const std::string& v : more) {
            m_text << (first ? "" : ",") << field(v);
            first = false;
        }
        m_text << "\n";
    }
    Status write(const std::string& path) const { return writeFileAtomically(path, m_text.str()); }

private:
    std::vector<std::string> m_columns;
    /// One field, quoted as RFC 4180 says when it holds a comma, a quote or a line break
    /// ("place a module, undo").
    template <typename T> static std::string field(const T& value) {
        std::ostringstream text;
        text << value;
        const std::string plain = text.str();
        if (plain.find_first_of(",\"\n") == std::string::npos)
            return plain;
        std::string quoted = "\"";
        for (char c : plain)
            quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
        return quoted + "\"";
    }
    std::ostringstream m_text;
};

std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

} // namespace

int runBench(const BenchOptions& options) {
    const auto start = Clock::now();
    const bool quick = options.quick;
    std::error_code ec;
    fs::create_directories(options.outDir, ec);
    if (ec)
        return fail(kExitBadInput, options.outDir + ": cannot create the output folder: " +
                                       ec.message());
    const std::string dir = options.outDir;
    const std::string cacheDir = cacheDirectory(options.cache);
    const int repeats = options.repeats > 0 ? options.repeats : (quick ? 15 : 60);
    // Probe updates per configuration: a quarter as many (each costs about a relight).
    const int probeRepeats = std::max(1, repeats / 4);
    const std::vector<std::string> levelNames =
        quick ? std::vector<std::string>{"default", "cedec_scale"}
              : std::vector<std::string>{"default", "closed_room", "ring", "teaser",
                                         "cedec_scale", "maze8", "maze16"};
    const std::vector<int> ks = quick ? std::vector<int>{1, 4, 16, 64}
                                      : std::vector<int>{1, 2, 4, 8, 16, 22, 32, 64};
    const std::vector<int> depths = quick ? std::vector<int>{0, 2} : std::vector<int>{0, 1, 2, 3};
    const std::vector<int> resolutions = quick ? std::vector<int>{4, 8} : std::vector<int>{4, 6, 8, 12};
    // Bounce tolerances, each with the loop's tail estimate (the default) and without it.
    const std::vector<double> tolerances = {1e-2, 3e-3, 1e-3, 1e-4};
    const std::vector<int> scaleSides = quick ? std::vector<int>{1, 2, 4, 8, 16, 32}
                                              : std::vector<int>{1, 2, 4, 8, 16, 32, 64};
    const std::vector<int> sampleCounts = quick ? std::vector<int>{630, 2520}
                                                : std::vector<int>{630, 1260, 2520, 5040};
    // In-module bounces of the precomputed transfer (0: all, by direct inversion), each with
    // the relight's error on one level: maze8, or the last level of a quick run.
    const std::vector<int> bounceCounts = quick ? std::vector<int>{1, 4, 0}
                                                : std::vector<int>{1, 2, 4, 8, 20, 0};
    const std::string bounceLevel = quick ? levelNames.back() : std::string("maze8");

    // Steps for the progress bar: levels x (sweep + tessellations + tolerances + the two
    // bfloat16 reconstructions, the two with the projection too and the fast end), scaling,
    // precompute runs, peak.
    const int steps = static_cast<int>(
        levelNames.size() * (kBasisTypeCount * ks.size() * depths.size() + depths.size() +
                             resolutions.size() + 2 * tolerances.size() + 5) +
        scaleSides.size() + sampleCounts.size() + bounceCounts.size() + resolutions.size() +
        levelNames.size() + 2 +
        static_cast<int>(std::count(levelNames.begin(), levelNames.end(), "cedec_scale")));
    ProgressBar bar("bench");
    int done = 0;
    auto tick = [&] { bar.update(++done, steps); };

    Csv relight("level,resolution,basis,k,depth,carry,bounce_tolerance,iterations,project_ms,"
                "propagate_ms,reconstruct_ms,total_ms,total_p10_ms,total_p90_ms,rel_rmse,"
                "rel_max,mean_bias,gflops,fraction_of_peak,pareto,probe_rel_rmse,probe_ms,"
                "probe_basis_rel_rmse,probe_basis_ms,tail,reconstruct,project");
    Csv referenceCsv("level,resolution,modules,vertices,reference_ms,direct_ms");
    Csv scaling("modules,vertices,total_ms,total_p10_ms,total_p90_ms,iterations,build_ms,"
                "operator_bytes,state_bytes,project_ms,propagate_ms,reconstruct_ms,"
                "project_gflops,propagate_gflops,reconstruct_gflops,project_fraction_of_peak,"
                "reconstruct_fraction_of_peak,total_gflops,bf16_total_ms,bf16_reconstruct_ms,"
                "bf16_both_total_ms,bf16_both_project_ms,bf16_both_reconstruct_ms");
    Csv precompute("samples,resolution,wall_ms,transfer_ms,prior_ms,bases_ms,interfaces_ms,"
                   "cache_bytes,bounces,level,rel_rmse,mean_bias");
    Csv cedecCsv("settings,k,depth,reconstruct,project,bounce_tolerance,vertices,relight_ms,"
                 "relight_p10_ms,relight_p90_ms,probes_grid2,probes_grid2_ms,probes_grid3,"
                 "probes_grid3_ms,probes_500_ms,gi_500_ms");

    // Peak first, on a quiet process.
    const Peak peak = measurePeak();
    tick();

    struct Row {
        std::string level;
        int resolution, k, depth;
        bool carry;
        bool tail; ///< the bounce loop's tail estimate (MrtSettings::tail)
        Precision reconstruct, project;
        std::string basis;
        double tolerance;
        Measured m;
        bool isDefault; ///< the default configuration (summary table)
        bool inFloat() const { ///< both per-vertex products in float (the sweeps' rows)
            return reconstruct == Precision::Float32 && project == Precision::Float32;
        }
    };
    std::vector<Row> rows;
    std::vector<CedecScale> cedecRows; ///< cedec_scale at k 22 with its probes
    std::shared_ptr<const Prepared> bouncePrepared; ///< bounceLevel at the default tessellation
    std::map<std::pair<std::string, int>, std::pair<double, std::size_t>> refInfo;
    std::map<std::string, std::unique_ptr<ModuleCache>> caches;
    auto cacheFor = [&](int resolution, double cellSize) -> ModuleCache& {
        const std::string key = std::to_string(resolution) + "/" + fmt(cellSize);
        auto& c = caches[key];
        if (!c)
            c = std::make_unique<ModuleCache>(
                cacheDir, precomputeSettings(options.cache, resolution, cellSize));
        return *c;
    };

    for (const std::string& name : levelNames) {
        const std::string path = options.levelsDir + "/" + name + ".json";
        auto level = loadLevel(path);
        if (!level)
            return fail(kExitBadInput, level.error());
        for (int resolution : resolutions) {
            // The full sweep at the default tessellation; the default configuration at the others.
            const bool full = resolution == kDefaultResolution;
            const bool referenceFits = level->cells.size() <= 64 || resolution <= 8;
            // Shared: the bounce sweep below relights one level again, against this reference.
            const auto prepared =
                std::make_shared<const Prepared>(prepare(name, *level, resolution, referenceFits));
            const Prepared& p = *prepared;
            if (name == bounceLevel && resolution == kDefaultResolution)
                bouncePrepared = prepared;
            referenceCsv.row(name, resolution, level->cells.size(), p.mesh->vertices().size(),
                             fmt(p.referenceMs), fmt(p.directMs));
            refInfo[{name, resolution}] = {p.referenceMs, p.mesh->vertices().size()};
            ModuleCache& cache = cacheFor(resolution, level->cellSize);
            auto run = [&](BasisType basis, int k, int depth, double tolerance, bool carry,
                           bool isDefault, bool tail = true,
                           Precision reconstruct = Precision::Float32,
                           Precision project = Precision::Float32) {
                MrtSettings s;
                s.basis = basis;
                s.k = k;
                s.depth = depth;
                s.carry = carry;
                s.tolerance = tolerance;
                s.tail = tail;
                s.reconstruct = reconstruct;
                s.project = project;
                rows.push_back({name, resolution, k, depth, carry, tail, reconstruct, project,
                                basisTypeName(basis), tolerance,
                                measure(p, cache, s, repeats, probeRepeats), isDefault});
                tick();
            };
            if (full) {
                for (BasisType basis : kAllBasisTypes)
                    for (int k : ks)
                        for (int depth : depths)
                            run(basis, k, depth, 1e-3, true, false);
                // CEDEC's truncation: light still travelling after `depth` cells is dropped.
                for (int depth : depths)
                    run(BasisType::Hybrid, 16, depth, 1e-3, false, false);
                for (double tol : tolerances)
                    for (bool tail : {true, false})
                        run(BasisType::Hybrid, 16, 2, tol, true, false, tail);
                // The reconstruction in bfloat16, then the projection too, at depths 1 and 2
                // (their float rows are in the depth sweep above).
                for (Precision project : {Precision::Float32, Precision::BFloat16})
                    for (int depth : {1, 2})
                        run(BasisType::Hybrid, 16, depth, 1e-3, true, false, true,
                            Precision::BFloat16, project);
                // The fast end: depth 1 (its carry folded into the exchange), both products
                // in bfloat16, the loop stopped at 1e-2 and its tail adding the rest.
                run(BasisType::Hybrid, 16, 1, 1e-2, true, false, true, Precision::BFloat16,
                    Precision::BFloat16);
            }
            run(BasisType::Hybrid, 16, 2, 1e-3, true, true);
            if (name == "cedec_scale" && full) {
                // CEDEC's k 22, at the defaults and at the fast end.
                MrtSettings s;
                s.k = 22;
                cedecRows.push_back(measureCedecScale(p, cache, "defaults", s, repeats));
                s.depth = 1;
                s.reconstruct = s.project = Precision::BFloat16;
                s.tolerance = 1e-2;
                cedecRows.push_back(measureCedecScale(p, cache, "fast", s, repeats));
                tick();
            }
        }
    }

    // Pareto front per level at the default tessellation: no other configuration is both
    // faster and more accurate.
    std::vector<bool> pareto(rows.size(), false);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        if (rows[i].resolution != kDefaultResolution)
            continue;
        bool dominated = false;
        for (std::size_t j = 0; j < rows.size() && !dominated; ++j)
            dominated = j != i && rows[j].level == rows[i].level &&
                        rows[j].resolution == kDefaultResolution &&
                        rows[j].m.total.median <= rows[i].m.total.median &&
                        rows[j].m.error.relRmse <= rows[i].m.error.relRmse &&
                        (rows[j].m.total.median < rows[i].m.total.median ||
                         rows[j].m.error.relRmse < rows[i].m.error.relRmse);
        pareto[i] = !dominated;
    }
    // The front on its own, per level in order of time, for the plots to draw as one line.
    Csv paretoCsv(
        "level,total_ms,rel_rmse,basis,k,depth,carry,bounce_tolerance,tail,reconstruct,project");
    {
        std::vector<std::size_t> front;
        for (std::size_t i = 0; i < rows.size(); ++i)
            if (pareto[i])
                front.push_back(i);
        std::stable_sort(front.begin(), front.end(), [&](std::size_t a, std::size_t b) {
            return std::tie(rows[a].level, rows[a].m.total.median) <
                   std::tie(rows[b].level, rows[b].m.total.median);
        });
        for (std::size_t i : front)
            paretoCsv.row(rows[i].level, fmt(rows[i].m.total.median), fmt(rows[i].m.error.relRmse),
                          rows[i].basis, rows[i].k, rows[i].depth, rows[i].carry ? 1 : 0,
                          fmt(rows[i].tolerance), rows[i].tail ? 1 : 0,
                          precisionName(rows[i].reconstruct), precisionName(rows[i].project));
    }
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        const double gflops = r.m.work.flops() / (r.m.total.median / 1000) / 1e9;
        // Without a reference (the largest levels at the finest tessellation) the error
        // fields are empty, not zero.
        auto error = [&](double v) { return r.m.hasError ? fmt(v) : std::string(); };
        const MeasuredProbes &exact = r.m.probes[0], &basis = r.m.probes[1];
        relight.row(r.level, r.resolution, r.basis, r.k, r.depth, r.carry ? 1 : 0,
                    fmt(r.tolerance),
                    r.m.iterations, fmt(r.m.project.median), fmt(r.m.propagate.median),
                    fmt(r.m.reconstruct.median), fmt(r.m.total.median), fmt(r.m.total.p10),
                    fmt(r.m.total.p90), error(r.m.error.relRmse), error(r.m.error.relMax),
                    error(r.m.error.meanBias), fmt(gflops), fmt(gflops / peak.gflops),
                    pareto[i] ? 1 : 0, error(exact.error.relRmse), error(exact.update.median),
                    error(basis.error.relRmse), error(basis.update.median), r.tail ? 1 : 0,
                    precisionName(r.reconstruct), precisionName(r.project));
    }

    // Scaling with level size, default settings.
    struct ScalingRow {
        int modules = 0, vertices = 0;
        Measured m;
        Measured bf16;     ///< the same with the reconstruction in bfloat16
        Measured bf16Both; ///< ... and the projection too
    };
    std::vector<ScalingRow> scalingRows;
    for (int side : scaleSides) {
        const Level maze = randomMaze(side, side, 4242u + side);
        const Prepared p = prepare("maze", maze, kDefaultResolution, false);
        MrtSettings s;
        const int reps = side >= 32 ? repeats / 3 + 1 : repeats;
        const Measured m = measure(p, cacheFor(kDefaultResolution, maze.cellSize), s, reps, 0);
        s.reconstruct = Precision::BFloat16;
        const Measured bf16 = measure(p, cacheFor(kDefaultResolution, maze.cellSize), s, reps, 0);
        s.project = Precision::BFloat16;
        const Measured bf16Both =
            measure(p, cacheFor(kDefaultResolution, maze.cellSize), s, reps, 0);
        const double state =
            static_cast<double>(p.mesh->vertices().size()) * 3 * (8 + 4 + 4 + 8);
        auto gflops = [](double flops, double ms) { return flops / (ms / 1000) / 1e9; };
        const double pg = gflops(m.work.project, m.project.median);
        const double rg = gflops(m.work.reconstruct, m.reconstruct.median);
        scaling.row(maze.cells.size(), p.mesh->vertices().size(), fmt(m.total.median),
                    fmt(m.total.p10), fmt(m.total.p90), m.iterations, fmt(m.buildMs),
                    fmt(m.work.operatorBytes), fmt(state), fmt(m.project.median),
                    fmt(m.propagate.median), fmt(m.reconstruct.median), fmt(pg),
                    fmt(gflops(m.work.propagate, m.propagate.median)), fmt(rg),
                    fmt(pg / peak.gflops), fmt(rg / peak.gflops),
                    fmt(gflops(m.work.flops(), m.total.median)), fmt(bf16.total.median),
                    fmt(bf16.reconstruct.median), fmt(bf16Both.total.median),
                    fmt(bf16Both.project.median), fmt(bf16Both.reconstruct.median));
        scalingRows.push_back({static_cast<int>(maze.cells.size()),
                               static_cast<int>(p.mesh->vertices().size()), m, bf16, bf16Both});
        tick();
    }

    // Edit latency on the 32x32 maze: from a command to relit vertex values through the
    // Relighter (what the editor and scripts use), against a full rebuild in the same run.
    // Each edit runs twice: answers dropped at once (a script), and the previous answer held
    // while the next is computed (the editor shows one while its worker relights).
    const std::vector<std::string> stageNames = {"mesh",      "scene",     "visibility",
                                                 "direct",    "operators", "carry",
                                                 "project",   "propagate", "reconstruct"};
    std::string latencyHeader = "edit,held,gi,median_ms,p10_ms,p90_ms,speedup,layout,direct_recomputed,"
                                "visibility_recomputed,channels,cells_updated";
    for (const std::string& st : stageNames)
        latencyHeader += "," + st + "_ms";
    Csv latency(latencyHeader);
    std::ostringstream latencyMd;
    {
        auto maze = loadLevel(options.levelsDir + "/maze32.json");
        if (!maze)
            return fail(kExitBadInput, maze.error());
        RelightSettings rsDefault;
        rsDefault.cacheDir = cacheDir;
        const int reps = std::min(quick ? 3 : 11, repeats);
        // A fresh Relighter each time: mesh, scene, every light and the solver.
        std::vector<double> fullMs;
        for (int r = 0; r < reps; ++r) {
            Relighter fresh;
            const auto t0 = Clock::now();
            (void)fresh.relight(*maze, rsDefault);
            fullMs.push_back(msSince(t0));
        }
        const Spread full = spreadOf(fullMs);
        // `local`: the GI after an edit is updated from the last answer (the default), else
        // the bounce loop runs over the whole level each time.
        auto timeEdit = [&](const char* name, const std::function<void(Level&, int)>& edit,
                            bool held, bool local) {
            RelightSettings rs = rsDefault;
            rs.localUpdate = local;
            Relighter relighter;
            Level level = *maze;
            auto shown = relighter.relight(level, rs);
            if (!shown)
                return;
            if (!held) // a script's answers are dropped as soon as it has read them
                shown = Result<std::shared_ptr<const LevelLighting>>(
                    std::shared_ptr<const LevelLighting>());
            std::vector<double> ms;
            std::map<std::string, std::vector<double>> stages;
            Json plan;
            for (int r = 0; r < reps; ++r) {
                edit(level, r);
                const auto t0 = Clock::now();
                auto lit = relighter.relight(level, rs);
                ms.push_back(msSince(t0));
                if (!lit)
                    continue;
                plan = (*lit)->plan;
                for (const std::string& st : stageNames)
                    stages[st].push_back((*lit)->stages.value(st, 0.0));
                if (held)
                    shown = lit;
            }
            const Spread sp = spreadOf(ms);
            const int visibility =
                plan.contains("edit") ? plan["edit"].value("visibility_recomputed", 0) : 0;
            const Json bounce = plan.value("bounce", Json::object());
            const std::string gi = bounce.value("mode", std::string("none"));
            const int cellsUpdated =
                bounce.contains("update") ? bounce["update"].value("cells_updated", 0)
                                          : (gi == "none" ? 0 : static_cast<int>(level.cells.size()));
            latencyMd << "| " << name << " | " << (held ? "yes" : "no") << " | " << gi << " | "
                      << cellsUpdated << " | " << fmt(sp.median)
                      << " | " << fmt(full.median / sp.median) << "x | "
                      << plan.value("layout", std::string("?")) << " |";
            // One field per stage (joined into one string they became one quoted field).
            std::vector<std::string> stageCols;
            for (const std::string& st : stageNames) {
                const double v = spreadOf(stages[st]).median;
                stageCols.push_back(fmt(v));
                latencyMd << " " << fmt(v) << " |";
            }
            latencyMd << "\n";
            latency.rowThen(stageCols, name, held ? 1 : 0, gi, fmt(sp.median), fmt(sp.p10),
                            fmt(sp.p90), fmt(full.median / sp.median),
                            plan.value("layout", std::string("?")),
                            plan.contains("direct") ? plan["direct"].value("recomputed", 0) : 0,
                            visibility, plan.value("channels", 3), cellsUpdated);
        };
        for (const auto& [held, local] : {std::pair{false, true}, {true, true}, {true, false}}) {
            auto time = [&, held = held, local = local](const char* name, const auto& edit, bool) {
                timeEdit(name, edit, held, local);
            };
            time("nothing changed", [](Level&, int) {}, held);
            time("move a light", [](Level& l, int) { l.lights[0].position.x += 0.01; }, held);
            // A quarter turn each time: four layouts in turn, so no kept mesh already holds
            // the next one (a half turn back and forth would be an undo).
            time("rotate a module", [](Level& l, int) {
                Cell& c = l.cells[l.cells.size() / 2];
                c.rotation = (c.rotation + 90) % 360;
            }, held);
            // Place a dead end off the maze's edge, then take it away again (undo).
            Cell placed = maze->cells.front();
            placed.x = -1;
            placed.module = ModuleType::DeadEnd;
            placed.rotation = 90;
            time("place a module, undo", [&](Level& l, int r) {
                if (r % 2 == 0)
                    l.cells.push_back(placed);
                else
                    l.cells.pop_back();
            }, held);
            // Erase the middle cell (the cells after it move down one index), then put it back
            // where it was (an undo restores the level as it was, cell order included).
            Cell erased;
            const long middle = static_cast<long>(maze->cells.size() / 2);
            time("erase a module, undo", [&](Level& l, int r) {
                if (r % 2 == 0) {
                    erased = l.cells[static_cast<std::size_t>(middle)];
                    l.cells.erase(l.cells.begin() + middle);
                } else {
                    l.cells.insert(l.cells.begin() + middle, erased);
                }
            }, held);
        }
        latencyMd << "| full rebuild | - | full | " << maze->cells.size() << " | "
                  << fmt(full.median) << " | 1x | rebuilt |\n";
        latency.rowThen(std::vector<std::string>(stageNames.size()), "full rebuild", 0, "full",
                        fmt(full.median), fmt(full.p10), fmt(full.p90), 1, "rebuilt",
                        maze->lights.size(), maze->cells.size(), 3, maze->cells.size());
        tick();
    }

    // What each skip of the simulation plan saves, on the sample levels.
    Csv skipsCsv("level,skip,exact,with_ms,without_ms,saved");
    std::ostringstream skipsMd;
    for (const std::string& name : levelNames) {
        auto level = loadLevel(options.levelsDir + "/" + name + ".json");
        if (!level)
            return fail(kExitBadInput, level.error());
        for (const SkipSaving& k : measureSkips(name, *level, cacheDir, quick ? 3 : 9)) {
            const double saved = k.withMs > 0 ? k.withoutMs / k.withMs : 0;
            skipsCsv.row(k.level, k.skip, k.exact, fmt(k.withMs), fmt(k.withoutMs), fmt(saved));
            skipsMd << "| " << k.level << " | " << k.skip << " | " << k.exact << " | "
                    << fmt(k.withMs) << " | " << fmt(k.withoutMs) << " | " << fmt(saved)
                    << "x |\n";
        }
        tick();
    }

    // Precompute cost against light samples, tessellation and in-module bounces, from an empty
    // cache each time; with truncated bounces, also what they cost the relight's accuracy.
    struct BounceRow {
        int bounces;
        double transferMs, wallMs;
        std::uintmax_t bytes;
        LightingError error;
    };
    std::vector<BounceRow> bounceRows;
    auto precomputeRun = [&](int samples, int resolution, int bounces) {
        const std::string tmp = dir + "/precompute-cache";
        fs::remove_all(tmp, ec);
        CacheOptions o = options.cache;
        o.samples = samples;
        o.bounces = bounces;
        ModuleCache cache(tmp, precomputeSettings(o, resolution, 4.0));
        std::vector<ModuleVariant> variants;
        for (ModuleType t : kAllModuleTypes)
            variants.push_back({t, Materials{}});
        const auto t = Clock::now();
        const auto tInterfaces = Clock::now();
        cache.interfaces();
        const double interfacesMs = msSince(tInterfaces);
        cache.prepare(variants);
        const double wall = msSince(t);
        PrecomputeTimings sum;
        for (const auto& v : variants) {
            const auto m = cache.get(v);
            sum.transfer += m->timings.transfer;
            sum.prior += m->timings.prior;
            sum.bases += m->timings.bases;
        }
        std::uintmax_t bytes = 0;
        for (const auto& e : fs::directory_iterator(tmp, ec))
            bytes += e.file_size();
        // The bounce sweep's rows, and the all-bounce run they compare with: the level's other
        // variants (its own albedos) are precomputed here, after the timing, into the same
        // cache; then the default relight against the reference.
        const bool bounceSweep = bounces > 0 || (samples == CacheOptions{}.samples &&
                                                 resolution == kDefaultResolution);
        std::string level, relRmse, bias;
        if (bounceSweep && bouncePrepared && !bouncePrepared->reference.empty()) {
            const Measured m = measure(*bouncePrepared, cache, MrtSettings{}, 5, 0);
            level = bounceLevel;
            relRmse = fmt(m.error.relRmse);
            bias = fmt(m.error.meanBias);
            bounceRows.push_back({bounces, sum.transfer, wall, bytes, m.error});
        }
        precompute.row(samples, resolution, fmt(wall), fmt(sum.transfer), fmt(sum.prior),
                       fmt(sum.bases), fmt(interfacesMs), bytes, bounces, level, relRmse, bias);
        fs::remove_all(tmp, ec);
        tick();
    };
    // Samples at the default tessellation, then tessellations at the default samples (the
    // pair both sweeps share runs once).
    std::set<std::tuple<int, int, int>> precomputed;
    auto precomputeOnce = [&](int samples, int resolution, int bounces) {
        if (precomputed.insert({samples, resolution, bounces}).second)
            precomputeRun(samples, resolution, bounces);
        else
            tick();
    };
    for (int samples : sampleCounts)
        precomputeOnce(samples, kDefaultResolution, 0);
    for (int resolution : resolutions)
        precomputeOnce(2520, resolution, 0);
    for (int bounces : bounceCounts)
        precomputeOnce(CacheOptions{}.samples, kDefaultResolution, bounces);
    bar.finish();
    for (const CedecScale& c : cedecRows)
        cedecCsv.row(c.name, c.settings.k, c.settings.depth, precisionName(c.settings.reconstruct),
                     precisionName(c.settings.project), fmt(c.settings.tolerance),
                     refInfo[{"cedec_scale", kDefaultResolution}].second, fmt(c.relight.median),
                     fmt(c.relight.p10), fmt(c.relight.p90), c.probeCount[0],
                     fmt(c.probes[0].median), c.probeCount[1], fmt(c.probes[1].median),
                     fmt(c.probesAt500()), fmt(c.relight.median + c.probesAt500()));

    for (auto [csv, file] : {std::pair{&relight, "relight.csv"}, {&referenceCsv, "reference.csv"},
                             {&scaling, "scaling.csv"}, {&precompute, "precompute.csv"},
                             {&latency, "edit_latency.csv"}, {&skipsCsv, "skips.csv"},
                             {&paretoCsv, "pareto.csv"}, {&cedecCsv, "cedec_scale.csv"}})
        if (Status s = csv->write(dir + "/" + file); !s)
            return fail(kExitRuntime, s.error());

    // Summary: the default configuration per level, the Pareto front, the machine's peak.
    std::ostringstream md;
    md << "# mrt bench" << (quick ? " --quick" : "") << "\n\n";
    md << "Peak on " << workerThreadCount() << " threads: " << fmt(peak.gflops) << " GFLOP/s fp32 ("
       << peak.kernelLanes << "-wide FMA loop, the kernels' width; fractions of peak are against it), "
       << fmt(peak.gflopsAvx2) << " GFLOP/s with 8-wide AVX2, " << fmt(peak.gbPerS)
       << " GB/s streaming read. Timings are medians of " << repeats
       << " relights (p10-p90 in the CSV); errors are against the reference solve.\n\n";
    md << "## Default settings (hybrid, k 16, depth 2, bounce tolerance 1e-3)\n\n";
    md << "Probes: the default grid (4, 64 per cell) against the reference irradiance at "
       << kProbePointsPerCell << " scattered points per cell facing six ways; \"exact\" and "
          "\"basis\" are the two ways they see their cell's direct light (probe_direct).\n\n";
    md << "| level | res | vertices | relight ms | project | propagate | reconstruct | "
          "iterations | rel_rmse | mean_bias | reference ms | speed-up | GFLOP/s | "
          "probe rel_rmse exact / basis | probe update ms exact / basis |\n";
    md << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
          "| --- |\n";
    for (const std::string& name : levelNames)
        for (const Row& r : rows)
            if (r.level == name && r.isDefault) {
                const auto [refMs, vertices] = refInfo[{name, r.resolution}];
                md << "| " << name << " | " << r.resolution << " | " << vertices << " | "
                   << fmt(r.m.total.median) << " | " << fmt(r.m.project.median) << " | "
                   << fmt(r.m.propagate.median) << " | " << fmt(r.m.reconstruct.median) << " | "
                   << r.m.iterations << " | "
                   << (r.m.hasError ? fmt(r.m.error.relRmse) : "-") << " | "
                   << (r.m.hasError ? fmt(r.m.error.meanBias) : "-") << " | "
                   << (refMs > 0 ? fmt(refMs) : "-")
                   << " | " << (refMs > 0 ? fmt(refMs / r.m.total.median) + "x" : "-") << " | "
                   << fmt(r.m.work.flops() / (r.m.total.median / 1000) / 1e9) << " | ";
                if (r.m.hasError)
                    md << fmt(r.m.probes[0].error.relRmse) << " / "
                       << fmt(r.m.probes[1].error.relRmse) << " | "
                       << fmt(r.m.probes[0].update.median) << " / "
                       << fmt(r.m.probes[1].update.median) << " |\n";
                else
                    md << "- | - |\n";
            }
    md << "\n## Depth, with and without carry (hybrid, k 16, resolution 8)\n\n"
       << "Without carry, light still travelling after `depth` cells is dropped (CEDEC's "
          "truncation); with carry (the default) it goes on in the next bounce iteration.\n\n"
       << "| level | depth | carry | rel_rmse | mean_bias | iterations | relight ms |\n"
       << "| --- | --- | --- | --- | --- | --- | --- |\n";
    std::set<std::tuple<std::string, int, bool>> shown; // the tolerance sweep repeats one
    for (const std::string& name : levelNames)
        for (int carry : {0, 1})
            for (const Row& r : rows)
                if (r.level == name && r.resolution == kDefaultResolution && r.basis == "hybrid" &&
                    r.k == 16 && r.tolerance == 1e-3 && r.tail && r.carry == (carry == 1) &&
                    r.inFloat() && shown.insert({name, r.depth, r.carry}).second)
                    md << "| " << name << " | " << r.depth << " | " << (r.carry ? "on" : "off")
                       << " | " << fmt(r.m.error.relRmse) << " | " << fmt(r.m.error.meanBias)
                       << " | " << r.m.iterations << " | " << fmt(r.m.total.median) << " |\n";
    md << "\n## Bounce tolerance, with and without the tail (hybrid, k 16, depth 2, resolution "
          "8)\n\n"
       << "The tail adds the bounces the loop did not run, estimated from its last two "
          "iterations (MrtSettings::tail, on by default).\n\n"
       << "| level | bounce tolerance | tail | iterations | rel_rmse | mean_bias | relight ms |\n"
       << "| --- | --- | --- | --- | --- | --- | --- |\n";
    for (const std::string& name : levelNames)
        for (double tol : tolerances)
            for (bool tail : {true, false})
                for (const Row& r : rows)
                    if (r.level == name && r.resolution == kDefaultResolution && !r.isDefault &&
                        r.basis == "hybrid" && r.k == 16 && r.depth == 2 && r.carry &&
                        r.tolerance == tol && r.tail == tail && r.inFloat()) {
                        md << "| " << name << " | " << fmt(tol) << " | " << (tail ? "on" : "off")
                           << " | " << r.m.iterations << " | " << fmt(r.m.error.relRmse) << " | "
                           << fmt(r.m.error.meanBias) << " | " << fmt(r.m.total.median) << " |\n";
                        break;
                    }
    md << "\n## Vertex products in bfloat16 (hybrid, k 16, resolution 8)\n\n"
       << "The reconstruction at every vertex, and the projection of the direct light, in "
          "float or with the operator and the vectors it meets rounded to bfloat16 and the sums "
          "in float (MrtSettings::reconstruct and ::project, `--reconstruct bf16 --project "
          "bf16`); the bounce loop is the same either way.\n\n"
       << "| level | depth | reconstruct | project | iterations | rel_rmse | mean_bias | "
          "relight ms | project ms | reconstruct ms |\n"
       << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    const std::pair<Precision, Precision> precisions[] = {
        {Precision::Float32, Precision::Float32},
        {Precision::BFloat16, Precision::Float32},
        {Precision::BFloat16, Precision::BFloat16}};
    for (const std::string& name : levelNames)
        for (int depth : {1, 2})
            for (const auto& [reconstruct, project] : precisions)
                for (const Row& r : rows)
                    if (r.level == name && r.resolution == kDefaultResolution && !r.isDefault &&
                        r.basis == "hybrid" && r.k == 16 && r.depth == depth && r.carry &&
                        r.tolerance == 1e-3 && r.tail && r.reconstruct == reconstruct &&
                        r.project == project) {
                        md << "| " << name << " | " << depth << " | "
                           << precisionName(reconstruct) << " | " << precisionName(project)
                           << " | " << r.m.iterations << " | " << fmt(r.m.error.relRmse) << " | "
                           << fmt(r.m.error.meanBias) << " | " << fmt(r.m.total.median) << " | "
                           << fmt(r.m.project.median) << " | " << fmt(r.m.reconstruct.median)
                           << " |\n";
                        break;
                    }
    md << "\n## Fast settings against the defaults (resolution 8)\n\n"
       << "Fast: depth 1, both vertex products in bfloat16, bounce tolerance 1e-2 with the tail "
          "(`--depth 1 --reconstruct bf16 --project bf16 --bounce-tolerance 1e-2`).\n\n"
       << "| level | default ms | default rel_rmse | fast ms | fast rel_rmse | iterations | faster "
          "|\n"
       << "| --- | --- | --- | --- | --- | --- | --- |\n";
    for (const std::string& name : levelNames) {
        const Row *defaults = nullptr, *fast = nullptr;
        for (const Row& r : rows) {
            if (r.level != name || r.resolution != kDefaultResolution)
                continue;
            if (r.isDefault)
                defaults = &r;
            else if (r.depth == 1 && r.tolerance == 1e-2 && r.project == Precision::BFloat16 &&
                     r.reconstruct == Precision::BFloat16)
                fast = &r;
        }
        if (defaults && fast)
            md << "| " << name << " | " << fmt(defaults->m.total.median) << " | "
               << fmt(defaults->m.error.relRmse) << " | " << fmt(fast->m.total.median) << " | "
               << fmt(fast->m.error.relRmse) << " | " << fast->m.iterations << " | "
               << fmt(defaults->m.total.median / fast->m.total.median) << "x |\n";
    }
    if (!cedecRows.empty()) {
        md << "\n## The CEDEC demo's scale (cedec_scale, resolution 8, k 22)\n\n"
           << "A relight and the light probes' update through the basis (probe_direct basis, "
              "in the relight's precision), medians; 500 probes interpolated between grid 2 "
              "and grid 3. Issue 8's target: the GI update at 10 800 vertices, k 22 and 500 "
              "probes in 0.1 ms.\n\n"
           << "| settings | relight ms | probes, grid 2 | ms | probes, grid 3 | ms | 500 probes "
              "ms | GI update ms |\n"
           << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
        for (const CedecScale& c : cedecRows)
            md << "| " << c.name << " | " << fmt(c.relight.median) << " | " << c.probeCount[0]
               << " | " << fmt(c.probes[0].median) << " | " << c.probeCount[1] << " | "
               << fmt(c.probes[1].median) << " | " << fmt(c.probesAt500()) << " | "
               << fmt(c.relight.median + c.probesAt500()) << " |\n";
    }
    md << "\n## Pareto front (rel_rmse against relight time), resolution 8\n\n";
    md << "| level | basis | k | depth | carry | bounce tolerance | tail | reconstruct | project | "
          "relight ms | rel_rmse |\n"
       << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (std::size_t i = 0; i < rows.size(); ++i)
        if (pareto[i])
            md << "| " << rows[i].level << " | " << rows[i].basis << " | " << rows[i].k << " | "
               << rows[i].depth << " | " << (rows[i].carry ? "on" : "off") << " | "
               << fmt(rows[i].tolerance) << " | " << (rows[i].tail ? "on" : "off") << " | "
               << precisionName(rows[i].reconstruct) << " | " << precisionName(rows[i].project)
               << " | " << fmt(rows[i].m.total.median) << " | " << fmt(rows[i].m.error.relRmse)
               << " |\n";
    md << "\n## Full relight against level size (random perfect mazes, default settings)\n\n"
       << "Stage throughput in GFLOP/s (the projection counts only the columns with direct "
          "light, as run) and as a fraction of the FMA peak above.\n\n"
       << "| modules | vertices | relight ms | project | propagate | reconstruct | iterations | "
          "project GFLOP/s | of peak | propagate GFLOP/s | reconstruct GFLOP/s | of peak | "
          "relight ms, bf16 reconstruction | its reconstruct | relight ms, bf16 both | its project "
          "|\n"
       << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | "
          "--- | --- |\n";
    for (const ScalingRow& r : scalingRows) {
        auto gflops = [](double flops, double ms) { return flops / (ms / 1000) / 1e9; };
        const double pg = gflops(r.m.work.project, r.m.project.median);
        const double rg = gflops(r.m.work.reconstruct, r.m.reconstruct.median);
        md << "| " << r.modules << " | " << r.vertices << " | " << fmt(r.m.total.median) << " | "
           << fmt(r.m.project.median) << " | " << fmt(r.m.propagate.median) << " | "
           << fmt(r.m.reconstruct.median) << " | " << r.m.iterations << " | " << fmt(pg) << " | "
           << fmt(100 * pg / peak.gflops) << " % | "
           << fmt(gflops(r.m.work.propagate, r.m.propagate.median)) << " | " << fmt(rg) << " | "
           << fmt(100 * rg / peak.gflops) << " % | " << fmt(r.bf16.total.median) << " | "
           << fmt(r.bf16.reconstruct.median) << " | " << fmt(r.bf16Both.total.median) << " | "
           << fmt(r.bf16Both.project.median) << " |\n";
    }
    md << "\n## In-module bounces of the precompute (2520 samples, resolution 8)\n\n"
       << "The transfer T inside a module with every bounce (direct inversion, the default) or "
          "only the first N (`--bounces N`, a truncated series); five module types from an empty "
          "cache, and the default relight of " << bounceLevel << " against the reference.\n\n"
       << "| bounces | transfer ms | precompute wall ms | cache MiB | rel_rmse | mean_bias |\n"
       << "| --- | --- | --- | --- | --- | --- |\n";
    // Every bounce (0) goes last.
    auto order = [](const BounceRow& r) { return r.bounces == 0 ? INT_MAX : r.bounces; };
    std::stable_sort(bounceRows.begin(), bounceRows.end(),
                     [&](const BounceRow& a, const BounceRow& b) { return order(a) < order(b); });
    for (const BounceRow& r : bounceRows)
        md << "| " << (r.bounces == 0 ? std::string("all") : std::to_string(r.bounces)) << " | "
           << fmt(r.transferMs) << " | " << fmt(r.wallMs) << " | "
           << fmt(static_cast<double>(r.bytes) / (1 << 20)) << " | " << fmt(r.error.relRmse)
           << " | " << fmt(r.error.meanBias) << " |\n";
    md << "\n## Edit latency, maze32 (1 024 modules), command to relit vertices\n\n"
       << "Median of " << std::min(quick ? 3 : 11, repeats)
       << " edits; \"held\": the previous answer is still held (as the editor does), so the "
          "Relighter updates another mesh than the one that answer shows. Stage columns are "
          "medians in ms.\n\n"
       << "\"gi\": local updates the cells the edit reaches from the "
          "last answer's bounce-loop state (the default), full runs the bounce loop over the "
          "whole level (`local_update` false).\n\n"
       << "| edit | held | gi | cells updated | median ms | vs full rebuild | layout | mesh | "
          "scene | visibility | direct | operators | carry | project | propagate | reconstruct "
          "|\n"
       << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | "
          "--- | --- |\n"
       << latencyMd.str();
    md << "\n## What each skip of the simulation plan saves (default settings, resolution 8)\n\n"
       << "Medians in ms: \"with\" is what the Relighter does, \"without\" the same work in "
          "full. \"exact\": the answer is the full path's (tests compare them to 1e-6 or bit for "
          "bit); \"bounded\": the local GI update, within its stated tolerance (levels under 128 "
          "cells run the whole loop: no row). A light moved and a layout edit run with the "
          "previous answer held, as in the editor; the layout edit's GI row is the whole "
          "relight.\n\n"
       << "| level | skip | exact | with ms | without ms | saved |\n"
       << "| --- | --- | --- | --- | --- | --- |\n"
       << skipsMd.str();
    md << "\nTotal bench time " << fmt(msSince(start) / 1000) << " s.\n";
    if (Status s = writeFileAtomically(dir + "/summary.md", md.str()); !s)
        return fail(kExitRuntime, s.error());

    // Plots, drawn by gnuplot from the CSV when it is installed.
    std::ostringstream gp;
    // noenhanced: level and column names hold underscores, which enhanced text would set as
    // subscripts ("cedec_scale" came out as "cedecscale" with a lowered s).
    gp << "set datafile separator ','\nset terminal pngcairo size 900,600 noenhanced\n"
          "set key outside\nset logscale xy\nset grid\n";
    // Columns by name (Csv::column): the relight plots had drawn reconstruct_ms against
    // total_p90_ms, and no Pareto front, after columns were added to relight.csv.
    auto rc = [&](const char* name) { return relight.column(name); };
    const std::string level = "strcol(" + rc("level").substr(1) + ")",
                      basis = "strcol(" + rc("basis").substr(1) + ")";
    for (const std::string& name : levelNames) {
        gp << "set output '" << name << "_error_vs_time.png'\n"
           << "set title 'MRT on " << name << ": error against relight time (resolution 8)'\n"
           << "set xlabel 'relight ms (median)'\nset ylabel 'rel_rmse vs reference'\n"
           << "plot for [b in 'hybrid direct indirect'] 'relight.csv' using (" << level
           << " eq '" << name << "' && " << rc("resolution") << " == 8 && " << basis
           << " eq b ? " << rc("total_ms") << " : 1/0):" << rc("rel_rmse").substr(1)
           << " with points title b, 'pareto.csv' using (strcol("
           << paretoCsv.column("level").substr(1) << ") eq '" << name << "' ? "
           << paretoCsv.column("total_ms") << " : 1/0):" << paretoCsv.column("rel_rmse").substr(1)
           << " with linespoints lw 2 title 'Pareto front'\n";
    }
    // Four long titles outside would squeeze the plot to a third of its width: inside, at the
    // top left, where the curves start low.
    gp << "set output 'scaling.png'\nset title 'Full relight against level size'\n"
          "set key inside top left\n"
          "set xlabel 'modules'\nset ylabel 'ms (median)'\n"
       << "plot 'scaling.csv' using " << scaling.column("modules").substr(1) << ":"
       << scaling.column("total_ms").substr(1)
       << " skip 1 with linespoints title 'relight', 'scaling.csv' using "
       << scaling.column("modules").substr(1) << ":" << scaling.column("bf16_total_ms").substr(1)
       << " skip 1 with linespoints title 'relight, bf16 reconstruction', 'scaling.csv' using "
       << scaling.column("modules").substr(1) << ":"
       << scaling.column("bf16_both_total_ms").substr(1)
       << " skip 1 with linespoints title 'relight, bf16 projection and reconstruction', "
          "'scaling.csv' using "
       << scaling.column("modules").substr(1) << ":(" << scaling.column("modules")
       << "*0.002) skip 1 with lines dt 2 title 'linear, 2 us per module'\n";
    gp << "set key outside\nunset logscale y\nset output 'precompute.png'\n"
          "set title 'Precompute, five module types'\n"
          "set xlabel 'light samples (resolution 8)'\nset ylabel 'wall ms'\n"
       << "plot 'precompute.csv' using (" << precompute.column("resolution") << " == 8 && "
       << precompute.column("bounces") << " == 0 ? "
       << precompute.column("samples") << " : 1/0):" << precompute.column("wall_ms").substr(1)
       << " skip 1 with linespoints title 'wall'\n";
    if (Status s = writeFileAtomically(dir + "/plots.gp", gp.str()); !s)
        return fail(kExitRuntime, s.error());
    const std::string plot = "cd '" + dir + "' && gnuplot plots.gp 2>/dev/null";
    const bool plotted = std::system("command -v gnuplot >/dev/null 2>&1") == 0 &&
                         std::system(plot.c_str()) == 0;

    std::printf("bench       %s in %.1f s; peak %.0f GFLOP/s, %.1f GB/s\n", dir.c_str(),
                msSince(start) / 1000, peak.gflops, peak.gbPerS);
    std::printf("wrote       relight.csv pareto.csv reference.csv scaling.csv precompute.csv "
                "edit_latency.csv skips.csv summary.md%s\n",
                plotted ? " and PNG plots" : " (gnuplot not found: no plots)");
    return kExitOk;
}

} // namespace mrt::cli
