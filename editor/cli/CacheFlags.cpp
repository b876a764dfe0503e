#include "CacheFlags.h"

#include "mrt/precompute/ModuleCache.h"

namespace mrt::cli {

void addCacheFlags(CLI::App& command, CacheOptions& options) {
    command
        .add_option("--cache-dir", options.dir,
                    "Module cache folder (default: $MRT_CACHE_DIR, else ~/.cache/mrt-editor)");
    command.add_option("--kmax", options.kMax, "Basis vectors precomputed per module")
        ->check(CLI::Range(1, 1024))
        ->capture_default_str();
    command
        .add_option("--samples", options.samples,
                    "Light samples of the prior, summed over the five types")
        ->check(CLI::Range(5, 1000000))
        ->capture_default_str();
}

std::string cacheDirectory(const CacheOptions& options) {
    return options.dir.empty() ? defaultCacheDirectory() : options.dir;
}

PrecomputeSettings precomputeSettings(const CacheOptions& options, int resolution,
                                      double cellSize) {
    PrecomputeSettings s;
    s.resolution = resolution;
    s.cellSize = cellSize;
    s.basis.kMax = options.kMax;
    s.prior.samples = options.samples;
    return s;
}

} // namespace mrt::cli
