#include "Commands.h"
#include "ExitCode.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/level/LevelIO.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/LitMesh.h"
#include "mrt/transport/RayScene.h"
#include "mrt/transport/ReferenceSolver.h"
#include "mrt/transport/TransferMatrix.h"

#include <chrono>
#include <cstdio>
#include <unistd.h>

namespace mrt::cli {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// The tessellation to use: the flag, else the level's settings.resolution, else the default.
Result<int> chooseResolution(const Level& level, const SolveOptions& options) {
    if (options.resolution > 0)
        return options.resolution;
    if (!level.settings.contains("resolution"))
        return kDefaultResolution;
    const Json& r = level.settings["resolution"];
    if (!r.is_number_integer() || r.get<int>() < 1 || r.get<int>() > kMaxResolution)
        return Error{options.level + ": settings.resolution: expected an integer in [1, " +
                     std::to_string(kMaxResolution) + "]"};
    return r.get<int>();
}

} // namespace

int runSolve(const SolveOptions& options) {
    const auto start = Clock::now();
    auto loaded = loadLevel(options.level);
    if (!loaded)
        return fail(kExitBadInput, loaded.error());
    const Level& level = *loaded;
    auto resolution = chooseResolution(level, options);
    if (!resolution)
        return fail(kExitBadInput, resolution.error());

    Json timings = Json::object();
    auto t = Clock::now();
    LevelMesh mesh(level, *resolution);
    timings["mesh"] = msSince(t);

    // Refuse a level whose transfer matrix would not fit, before allocating it.
    const double needed = 0.5 * static_cast<double>(TransferMatrix::peakBytesBound(mesh));
    const double physical =
        static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
    if (physical > 0 && needed > 0.8 * physical) {
        char message[256];
        std::snprintf(message, sizeof message,
                      ": too large for the reference solve at resolution %d: it needs about "
                      "%.1f GB and this machine has %.1f GB; use a lower --resolution",
                      *resolution, needed / 1e9, physical / 1e9);
        return fail(kExitBadInput, options.level + message);
    }

    t = Clock::now();
    RayScene scene(mesh);
    timings["scene"] = msSince(t);

    t = Clock::now();
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    timings["direct"] = msSince(t);

    t = Clock::now();
    TransferMatrix transfer(mesh, scene);
    timings["transfer"] = msSince(t);

    t = Clock::now();
    std::vector<Vec3> albedo;
    albedo.reserve(mesh.vertices().size());
    for (const auto& v : mesh.vertices())
        albedo.push_back(v.albedo);
    ReferenceSettings settings;
    settings.tolerance = options.tolerance;
    const ReferenceSolution solution = solveReference(transfer, albedo, direct, settings);
    timings["solve"] = msSince(t);

    if (!options.plyPath.empty()) {
        t = Clock::now();
        if (Status s = writeLitPly(options.plyPath, mesh, direct, solution.indirect); !s)
            return fail(kExitRuntime, s.error());
        timings["write"] = msSince(t);
    }
    timings["total"] = msSince(start);

    const LightingPower power = lightingPower(mesh, direct, solution.indirect);
    bool converged = true;
    Json iterations = Json::array();
    for (const auto& c : solution.channels) {
        converged = converged && c.converged;
        iterations.push_back(c.iterations);
    }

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
        out["reference"] = {{"tolerance", options.tolerance},
                            {"iterations", iterations},
                            {"converged", converged},
                            {"nonzeros", transfer.stats().nonZeros},
                            {"cell_pairs", transfer.stats().cellPairs},
                            {"traced_pairs", transfer.stats().tracedPairs},
                            {"rays", transfer.stats().rays}};
        if (!options.plyPath.empty())
            out["output"] = options.plyPath;
        std::printf("%s\n", out.dump(2).c_str());
    } else {
        std::printf("level       %s (\"%s\")\n", options.level.c_str(), level.name.c_str());
        std::printf("geometry    %zu modules, %zu vertices (resolution %d), %zu lights\n",
                    level.cells.size(), mesh.vertices().size(), *resolution, level.lights.size());
        std::printf("method      reference: global solve, tolerance %g, CG iterations %d/%d/%d "
                    "(R/G/B)%s\n",
                    options.tolerance, solution.channels[0].iterations,
                    solution.channels[1].iterations, solution.channels[2].iterations,
                    converged ? "" : ", NOT CONVERGED");
        std::printf("transfer    %zu non-zeros, %zu rays\n", transfer.stats().nonZeros,
                    transfer.stats().rays);
        std::printf("power       direct %.4g W, indirect %.4g W (indirect/direct %.4f)\n",
                    power.direct, power.indirect,
                    power.direct > 0 ? power.indirect / power.direct : 0.0);
        std::printf("timings ms ");
        for (auto it = timings.begin(); it != timings.end(); ++it)
            std::printf(" %s %.1f", it.key().c_str(), it.value().get<double>());
        std::printf("\n");
        if (!options.plyPath.empty())
            std::printf("wrote       %s\n", options.plyPath.c_str());
    }
    return converged ? kExitOk : fail(kExitRuntime, "reference solve did not converge");
}

} // namespace mrt::cli
