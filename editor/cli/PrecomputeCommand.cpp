#include "CacheFlags.h"
#include "Commands.h"
#include "ExitCode.h"
#include "ProgressBar.h"

#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace mrt::cli {

int runPrecompute(const PrecomputeOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    // What to precompute: the variants a level uses, or the named types with default albedos.
    std::vector<ModuleVariant> variants;
    int resolution = options.resolution > 0 ? options.resolution : kDefaultResolution;
    double cellSize = options.cellSize;
    if (!options.level.empty()) {
        auto level = loadLevel(options.level);
        if (!level)
            return fail(kExitBadInput, level.error());
        auto r = levelResolution(*level, options.resolution, options.level);
        if (!r)
            return fail(kExitBadInput, r.error());
        resolution = *r;
        cellSize = level->cellSize;
        for (int c = 0; c < static_cast<int>(level->cells.size()); ++c) {
            const ModuleVariant v = moduleVariantOf(*level, c);
            bool seen = false;
            for (const auto& u : variants)
                seen = seen || u == v;
            if (!seen)
                variants.push_back(v);
        }
    } else if (options.types.empty()) {
        for (ModuleType t : kAllModuleTypes)
            variants.push_back({t, Materials{}});
    } else {
        for (const std::string& name : options.types) {
            auto t = moduleTypeFromName(name);
            if (!t)
                return fail(kExitBadInput, "--types: unknown module type \"" + name +
                                               "\" (expected dead_end, corridor, corner, tee "
                                               "or cross)");
            variants.push_back({*t, Materials{}});
        }
    }

    ModuleCache cache(cacheDirectory(options.cache),
                      precomputeSettings(options.cache, resolution, cellSize));
    if (options.force) {
        std::error_code ec;
        for (const auto& v : variants)
            std::filesystem::remove(cache.pathFor(v), ec);
    }
    ProgressBar bar("precompute");
    cache.prepare(
        variants,
        [&](const std::string& line) {
            bar.finish();
            std::fprintf(stderr, "mrt: %s\n", line.c_str());
        },
        [&](int done, int total) { bar.update(done, total); });
    bar.finish();
    const double wallMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();

    const ModuleCache::Stats stats = cache.stats();
    Json modules = Json::array();
    PrecomputeTimings sum;
    std::uintmax_t bytes = 0;
    int samples = 0;
    for (const auto& v : variants) {
        const auto m = cache.get(v);
        std::error_code ec;
        const auto size = std::filesystem::file_size(cache.pathFor(v), ec);
        bytes += ec ? 0 : size;
        samples += m->priorSamples;
        sum.transfer += m->timings.transfer;
        sum.prior += m->timings.prior;
        sum.bases += m->timings.bases;
        Json kmax = Json::object();
        for (BasisType b : kAllBasisTypes)
            kmax[basisTypeName(b)] = m->basis(0, b).kMax();
        modules.push_back({{"module", moduleTypeName(v.type)},
                           {"vertices", m->vertexCount},
                           {"samples", m->priorSamples},
                           {"channels", m->channelCount()},
                           {"kmax", kmax},
                           {"timings_ms",
                            {{"transfer", m->timings.transfer},
                             {"prior", m->timings.prior},
                             {"bases", m->timings.bases}}},
                           {"file", cache.pathFor(v)},
                           {"bytes", ec ? 0 : size}});
    }

    {
        // The interface operators shared by every variant live in their own file.
        std::error_code ec;
        const auto size = std::filesystem::file_size(cache.interfacePath(), ec);
        bytes += ec ? 0 : size;
    }
    const bool interfacesComputed = stats.interfacesComputed;

    if (options.json) {
        Json out;
        out["cache_dir"] = cache.directory();
        out["resolution"] = resolution;
        out["kmax"] = options.cache.kMax;
        out["samples"] = samples;
        out["computed"] = stats.computed;
        out["loaded"] = stats.loaded;
        out["rejected"] = stats.rejected;
        out["interfaces"] = {{"file", cache.interfacePath()},
                             {"computed", interfacesComputed}};
        out["modules"] = modules;
        out["timings_ms"] = {{"transfer", sum.transfer},
                             {"prior", sum.prior},
                             {"bases", sum.bases},
                             {"total", wallMs}};
        out["cache_bytes"] = bytes;
        std::printf("%s\n", out.dump(2).c_str());
        return kExitOk;
    }
    std::printf("cache       %s\n", cache.directory().c_str());
    std::printf("settings    resolution %d, %d light samples in all, kmax %d\n", resolution,
                samples, options.cache.kMax);
    std::printf("%-10s %8s %8s %9s %11s %9s %9s %10s\n", "module", "vertices", "samples",
                "channels", "transfer ms", "prior ms", "bases ms", "file KiB");
    for (const Json& m : modules)
        std::printf("%-10s %8d %8d %9d %11.1f %9.1f %9.1f %10.1f\n",
                    m["module"].get<std::string>().c_str(), m["vertices"].get<int>(),
                    m["samples"].get<int>(), m["channels"].get<int>(),
                    m["timings_ms"]["transfer"].get<double>(),
                    m["timings_ms"]["prior"].get<double>(),
                    m["timings_ms"]["bases"].get<double>(), m["bytes"].get<double>() / 1024.0);
    std::printf("interfaces  %s (%s)\n", cache.interfacePath().c_str(),
                interfacesComputed ? "computed" : "loaded");
    std::printf("computed    %d, loaded %d, rejected %d\n", stats.computed, stats.loaded,
                stats.rejected);
    std::printf("timings ms  transfer %.1f, prior %.1f, bases %.1f (summed over modules); "
                "wall %.1f\n",
                sum.transfer, sum.prior, sum.bases, wallMs);
    std::printf("cache size  %.2f MiB\n", static_cast<double>(bytes) / (1024.0 * 1024.0));
    return kExitOk;
}

} // namespace mrt::cli
