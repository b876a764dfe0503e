#include "CacheFlags.h"
#include "Commands.h"
#include "ExitCode.h"
#include "ProgressBar.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/LightingError.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/LitMesh.h"
#include "mrt/transport/RayScene.h"
#include "mrt/transport/ReferenceSolver.h"
#include "mrt/transport/TransferMatrix.h"

#include <chrono>
#include <optional>
#include <cstdio>
#include <unistd.h>

namespace mrt::cli {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// The reference solve of a meshed level, with its statistics.
struct ReferenceRun {
    ReferenceSolution solution;
    TransferStats stats;
    double transferMs = 0;
    double solveMs = 0;
    bool converged = true;
};

/// Refuse a level whose transfer matrix would not fit, before allocating it.
Status checkReferenceFits(const LevelMesh& mesh, const std::string& path) {
    const double needed = 0.5 * static_cast<double>(TransferMatrix::peakBytesBound(mesh));
    const double physical =
        static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
    if (physical > 0 && needed > 0.8 * physical) {
        char message[256];
        std::snprintf(message, sizeof message,
                      ": too large for the reference solve at resolution %d: it needs about "
                      "%.1f GB and this machine has %.1f GB; use a lower --resolution",
                      mesh.resolution(), needed / 1e9, physical / 1e9);
        return Error{path + message};
    }
    return {};
}

ReferenceRun runReference(const LevelMesh& mesh, const RayScene& scene,
                          const std::vector<Vec3>& direct, double tolerance) {
    ReferenceRun run;
    auto t = Clock::now();
    TransferMatrix transfer(mesh, scene);
    run.transferMs = msSince(t);
    run.stats = transfer.stats();
    t = Clock::now();
    std::vector<Vec3> albedo;
    albedo.reserve(mesh.vertices().size());
    for (const auto& v : mesh.vertices())
        albedo.push_back(v.albedo);
    ReferenceSettings settings;
    settings.tolerance = tolerance;
    run.solution = solveReference(transfer, albedo, direct, settings);
    run.solveMs = msSince(t);
    for (const auto& c : run.solution.channels)
        run.converged = run.converged && c.converged;
    return run;
}

Json referenceJson(const ReferenceRun& run, double tolerance) {
    Json iterations = Json::array();
    for (const auto& c : run.solution.channels)
        iterations.push_back(c.iterations);
    return {{"tolerance", tolerance},
            {"iterations", iterations},
            {"converged", run.converged},
            {"nonzeros", run.stats.nonZeros},
            {"cell_pairs", run.stats.cellPairs},
            {"traced_pairs", run.stats.tracedPairs},
            {"rays", run.stats.rays}};
}

void printTimings(const Json& timings) {
    std::printf("timings ms ");
    for (auto it = timings.begin(); it != timings.end(); ++it)
        std::printf(" %s %.3f", it.key().c_str(), it.value().get<double>());
    std::printf("\n");
}

} // namespace

Result<int> levelResolution(const Level& level, int flag, const std::string& path) {
    int resolution = kDefaultResolution;
    if (flag > 0) {
        resolution = flag;
    } else if (level.settings.contains("resolution")) {
        const Json& r = level.settings["resolution"];
        if (!r.is_number_integer() || r.get<int>() < 1 || r.get<int>() > kMaxResolution)
            return Error{path + ": settings.resolution: expected an integer in [1, " +
                         std::to_string(kMaxResolution) + "]"};
        resolution = r.get<int>();
    }
    // Refuse a mesh too large for memory before building it.
    if (Status s = checkLevelResolution(level, resolution, path,
                                        flag > 0 ? "--resolution" : "settings.resolution");
        !s)
        return Error{s.error()};
    return resolution;
}

int runSolve(const SolveOptions& options) {
    const auto start = Clock::now();
    auto loaded = loadLevel(options.level);
    if (!loaded)
        return fail(kExitBadInput, loaded.error());
    const Level& level = *loaded;
    auto resolution = levelResolution(level, options.resolution, options.level);
    if (!resolution)
        return fail(kExitBadInput, resolution.error());
    const bool mrt = options.method == "mrt";
    const auto basis = basisTypeFromName(options.basis);
    if (mrt && !basis)
        return fail(kExitBadInput, "--basis: expected hybrid, direct or indirect");

    Json timings = Json::object();
    auto t = Clock::now();
    LevelMesh mesh(level, *resolution);
    timings["mesh"] = msSince(t);
    if (!mrt || options.compare)
        if (Status s = checkReferenceFits(mesh, options.level); !s)
            return fail(kExitBadInput, s.error());

    t = Clock::now();
    RayScene scene(mesh);
    timings["scene"] = msSince(t);

    t = Clock::now();
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    timings["direct"] = msSince(t);

    std::vector<Vec3> indirect;
    std::optional<ReferenceRun> reference;
    Json mrtJson;
    int iterations = 0, neighbourLinks = 0, throughLinks = 0, usedK = 0, variantCount = 0;
    bool bounceConverged = true;
    int probeCount = 0;
    Json plan;
    if (mrt) {
        // Fetch (or precompute on first use) the operators of every module variant.
        ModuleCache cache(cacheDirectory(options.cache),
                          precomputeSettings(options.cache, *resolution, level.cellSize));
        ProgressBar bar("precompute");
        t = Clock::now();
        MrtSettings settings;
        settings.basis = *basis;
        settings.k = options.k;
        settings.depth = options.depth;
        settings.carry = !options.noCarry;
        settings.tolerance = options.bounceTolerance;
        settings.reconstruct = *precisionFromName(options.reconstruct);
        settings.project = *precisionFromName(options.project);
        const MrtSolver solver(level, mesh, cache, settings, [&](const std::string& line) {
            bar.finish();
            std::fprintf(stderr, "mrt: %s\n", line.c_str());
        });
        bar.finish();
        timings["operators"] = msSince(t);
        // The simulation plan: grey albedo everywhere and grey lights need one channel.
        bool greyLights = true;
        for (const Light& l : level.lights)
            greyLights = greyLights && l.intensity.x == l.intensity.y && l.intensity.y == l.intensity.z;
        const bool single = solver.allGrey() && greyLights;
        const auto relightStart = Clock::now();
        MrtResult result = solver.relight(direct, single, !level.objects.empty());
        const double relightMs = msSince(relightStart);
        indirect = std::move(result.indirect);
        // Probes light the dynamic objects: only when the level has some (the plan says so).
        if (!level.objects.empty()) {
            const auto probeStart = Clock::now();
            ProbeSettings probeSettings;
            probeSettings.direct = *probeDirectFromName(options.probeDirect);
            LightProbes probes(level, mesh, cache, settings, probeSettings);
            const double buildMs = msSince(probeStart);
            probes.update(result, direct);
            timings["probes"] = probes.lastUpdateMs();
            timings["probe_operators"] = buildMs;
            probeCount = probes.probeCount();
        }
        timings["project"] = result.timings.project;
        timings["propagate"] = result.timings.propagate;
        timings["reconstruct"] = result.timings.reconstruct;
        timings["gi"] = relightMs;
        iterations = result.iterations;
        bounceConverged = result.converged;
        neighbourLinks = solver.neighbourLinks();
        throughLinks = solver.throughLinks();
        usedK = solver.usedK();
        variantCount = solver.variantCount();
        Json skipped = Json::array();
        if (single)
            skipped.push_back("channels: grey albedo and grey lights, one channel computed");
        if (level.objects.empty())
            skipped.push_back("probes: no dynamic objects");
        plan = {{"channels", single ? 1 : 3},
                {"probes", !level.objects.empty()},
                {"depth", options.depth},
                {"carry", !options.noCarry},
                {"bounce",
                 {{"iterations", result.iterations},
                  {"tolerance", options.bounceTolerance},
                  {"converged", result.converged}}},
                {"skipped", skipped}};
        const ModuleCache::Stats cs = cache.stats();
        mrtJson = {{"basis", basisTypeName(*basis)},
                   {"k", usedK},
                   {"k_requested", options.k},
                   {"depth", options.depth},
                   {"carry", !options.noCarry},
                   {"iterations", iterations},
                   {"converged", bounceConverged},
                   {"bounce_tolerance", options.bounceTolerance},
                   {"probe_direct", options.probeDirect},
                   {"reconstruct", options.reconstruct},
                   {"project", options.project},
                   {"variants", variantCount},
                   {"links", {{"neighbour", neighbourLinks}, {"through", throughLinks}}},
                   {"cache",
                    {{"directory", cache.directory()},
                     {"loaded", cs.loaded},
                     {"computed", cs.computed},
                     {"interfaces", cs.interfacesComputed ? "computed" : "loaded"},
                     {"rejected", cs.rejected},
                     {"compute_ms", cs.computeMs}}}};
    } else {
        reference = runReference(mesh, scene, direct, options.tolerance);
        timings["transfer"] = reference->transferMs;
        timings["solve"] = reference->solveMs;
        indirect = reference->solution.indirect;
    }

    if (!options.plyPath.empty()) {
        t = Clock::now();
        if (Status s = writeLitPly(options.plyPath, mesh, direct, indirect); !s)
            return fail(kExitRuntime, s.error());
        timings["write"] = msSince(t);
    }
    timings["total"] = msSince(start);

    // The comparison runs after "total": its cost is reported on its own.
    Json compare;
    if (mrt && options.compare) {
        reference = runReference(mesh, scene, direct, options.tolerance);
        const LightingError e = compareLighting(mesh, indirect, reference->solution.indirect);
        compare = {{"reference_ms", timings["direct"].get<double>() + reference->transferMs +
                                        reference->solveMs},
                   {"reference_transfer_ms", reference->transferMs},
                   {"reference_solve_ms", reference->solveMs},
                   {"rel_rmse", e.relRmse},
                   {"rel_max", e.relMax},
                   {"mean_bias", e.meanBias},
                   {"reference_mean_indirect", e.referenceMean}};
    }

    const LightingPower power = lightingPower(mesh, direct, indirect);
    if (options.json) {
        Json out;
        out["level"] = options.level;
        out["name"] = level.name;
        out["method"] = options.method;
        out["modules"] = level.cells.size();
        out["vertices"] = mesh.vertices().size();
        out["triangles"] = mesh.triangles().size();
        out["lights"] = level.lights.size();
        out["resolution"] = *resolution;
        out["timings_ms"] = timings;
        out["power"] = {{"direct", power.direct}, {"indirect", power.indirect}};
        if (mrt) {
            out["iterations"] = iterations;
            out["probes"] = probeCount;
            out["plan"] = plan;
            out["mrt"] = mrtJson;
        }
        if (reference)
            out["reference"] = referenceJson(*reference, options.tolerance);
        if (!compare.is_null())
            out["compare"] = compare;
        if (!options.plyPath.empty())
            out["output"] = options.plyPath;
        std::printf("%s\n", out.dump(2).c_str());
    } else {
        std::printf("level       %s (\"%s\")\n", options.level.c_str(), level.name.c_str());
        std::printf("geometry    %zu modules, %zu vertices (resolution %d), %zu lights\n",
                    level.cells.size(), mesh.vertices().size(), *resolution, level.lights.size());
        if (mrt)
            std::printf("method      mrt: %s basis, k %d, depth %d%s, %d module variants, %d "
                        "bounce iterations%s\n",
                        options.basis.c_str(), usedK, options.depth,
                        options.noCarry ? " (no carry)" : "", variantCount, iterations,
                        bounceConverged ? "" : " (NOT CONVERGED)");
        if (reference) {
            const auto& ch = reference->solution.channels;
            std::printf("reference   tolerance %g, CG iterations %d/%d/%d (R/G/B)%s, %zu "
                        "non-zeros, %zu rays\n",
                        options.tolerance, ch[0].iterations, ch[1].iterations, ch[2].iterations,
                        reference->converged ? "" : ", NOT CONVERGED",
                        reference->stats.nonZeros, reference->stats.rays);
        }
        std::printf("power       direct %.4g W, indirect %.4g W (indirect/direct %.4f)\n",
                    power.direct, power.indirect,
                    power.direct > 0 ? power.indirect / power.direct : 0.0);
        printTimings(timings);
        if (!compare.is_null())
            std::printf("compare     rel_rmse %.4f, rel_max %.4f, mean_bias %+.4f, reference "
                        "%.1f ms\n",
                        compare["rel_rmse"].get<double>(), compare["rel_max"].get<double>(),
                        compare["mean_bias"].get<double>(), compare["reference_ms"].get<double>());
        if (!options.plyPath.empty())
            std::printf("wrote       %s\n", options.plyPath.c_str());
    }
    if (reference && !reference->converged)
        return fail(kExitRuntime, "reference solve did not converge");
    return kExitOk;
}

} // namespace mrt::cli
