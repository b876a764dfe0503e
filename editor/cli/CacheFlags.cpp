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
    command
        .add_option("--field-positions", options.fieldPositions,
                    "Interface light field: position bins per edge of an opening")
        ->check(CLI::Range(1, 16))
        ->capture_default_str();
    command
        .add_option("--field-directions", options.fieldDirections,
                    "Interface light field: direction bins per edge of the hemisphere square")
        ->check(CLI::Range(1, 16))
        ->capture_default_str();
    command
        .add_option("--field-basis", options.fieldBasis,
                    "Interface light field: SVD basis vectors kept")
        ->check(CLI::Range(1, 4096))
        ->capture_default_str();
    command
        .add_option("--bounces", options.bounces,
                    "In-module bounces of the precomputed transfer: 0 every one (direct "
                    "inversion), N the first N only")
        ->check(CLI::Range(0, 10000))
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
    s.interfaces.positions = options.fieldPositions;
    s.interfaces.directions = options.fieldDirections;
    s.interfaces.basis = options.fieldBasis;
    s.bounces = options.bounces;
    return s;
}

} // namespace mrt::cli
