#include "mrt/runtime/Relighter.h"

#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"
#include "mrt/transport/ReferenceSolver.h"
#include "mrt/transport/TransferMatrix.h"

#include <chrono>

namespace mrt {

namespace {

Result<int> readInt(const Json& json, const char* key, const std::string& context, int lo,
                    int hi, int fallback) {
    if (!json.contains(key))
        return fallback;
    const Json& v = json[key];
    if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
        return Error{context + "." + key + ": expected an integer in [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]"};
    return v.get<int>();
}

} // namespace

Result<RelightSettings> relightSettingsFromJson(const Json& json, const std::string& context,
                                                RelightSettings base) {
    if (!json.is_object())
        return Error{context + ": expected an object"};
    if (json.contains("method")) {
        const Json& m = json["method"];
        if (m == "reference")
            base.method = RelightMethod::Reference;
        else if (m == "mrt")
            base.method = RelightMethod::Mrt;
        else
            return Error{context + ".method: expected \"mrt\" or \"reference\""};
    }
    auto resolution = readInt(json, "resolution", context, 1, kMaxResolution, base.resolution);
    if (!resolution)
        return Error{resolution.error()};
    auto k = readInt(json, "k", context, 1, 1024, base.k);
    if (!k)
        return Error{k.error()};
    auto depth = readInt(json, "depth", context, 0, 4, base.depth);
    if (!depth)
        return Error{depth.error()};
    base.resolution = *resolution;
    base.k = *k;
    base.depth = *depth;
    if (json.contains("basis")) {
        const Json& b = json["basis"];
        if (b != "hybrid" && b != "direct" && b != "indirect")
            return Error{context + ".basis: expected \"hybrid\", \"direct\" or \"indirect\""};
        base.basis = b.get<std::string>();
    }
    if (json.contains("tolerance")) {
        const Json& t = json["tolerance"];
        if (!t.is_number() || !(t.get<double>() > 0) || t.get<double>() > 0.5)
            return Error{context + ".tolerance: expected a number in (0, 0.5]"};
        base.tolerance = t.get<double>();
    }
    return base;
}

struct Relighter::State {
    /// Cached module operators, kept across relights while resolution, cell size and folder
    /// stay the same.
    std::unique_ptr<ModuleCache> cache;
};

Relighter::Relighter() : m_state(std::make_unique<State>()) {}
Relighter::~Relighter() = default;

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

} // namespace

Result<std::shared_ptr<const LevelLighting>> Relighter::relight(const Level& level,
                                                                 const RelightSettings& settings) {
    const auto start = Clock::now();
    const int resolution = settings.resolution > 0 ? settings.resolution : kDefaultResolution;
    auto lighting = std::make_shared<LevelLighting>();
    lighting->method = settings.method;

    auto t = Clock::now();
    auto mesh = std::make_shared<LevelMesh>(level, resolution);
    lighting->mesh = mesh;
    lighting->stages["mesh"] = msSince(t);

    t = Clock::now();
    RayScene scene(*mesh);
    lighting->stages["scene"] = msSince(t);

    t = Clock::now();
    lighting->direct = computeDirectIrradiance(*mesh, scene, level.lights);
    lighting->stages["direct"] = msSince(t);

    if (settings.method == RelightMethod::Reference) {
        t = Clock::now();
        TransferMatrix transfer(*mesh, scene);
        lighting->stages["transfer"] = msSince(t);
        t = Clock::now();
        std::vector<Vec3> albedo;
        albedo.reserve(mesh->vertices().size());
        for (const auto& v : mesh->vertices())
            albedo.push_back(v.albedo);
        ReferenceSettings reference;
        reference.tolerance = settings.tolerance;
        lighting->indirect = solveReference(transfer, albedo, lighting->direct, reference).indirect;
        lighting->stages["solve"] = msSince(t);
    } else {
        const std::string dir =
            settings.cacheDir.empty() ? defaultCacheDirectory() : settings.cacheDir;
        auto basis = basisTypeFromName(settings.basis);
        if (!basis)
            return Error{"unknown basis \"" + settings.basis + "\""};
        State& state = *m_state;
        if (!state.cache || state.cache->directory() != dir ||
            state.cache->settings().resolution != resolution ||
            state.cache->settings().cellSize != level.cellSize) {
            PrecomputeSettings precompute;
            precompute.resolution = resolution;
            precompute.cellSize = level.cellSize;
            state.cache = std::make_unique<ModuleCache>(dir, precompute);
        }
        t = Clock::now();
        MrtSettings mrt;
        mrt.basis = *basis;
        mrt.k = settings.k;
        mrt.depth = settings.depth;
        mrt.tolerance = settings.tolerance;
        const MrtSolver solver(level, *mesh, *state.cache, mrt);
        lighting->stages["operators"] = msSince(t);
        MrtResult result = solver.relight(lighting->direct);
        lighting->indirect = std::move(result.indirect);
        lighting->stages["project"] = result.timings.project;
        lighting->stages["propagate"] = result.timings.propagate;
        lighting->stages["reconstruct"] = result.timings.reconstruct;
        lighting->k = solver.usedK();
        lighting->depth = settings.depth;
        lighting->iterations = result.iterations;
    }
    lighting->milliseconds = msSince(start);
    return std::shared_ptr<const LevelLighting>(lighting);
}

} // namespace mrt
