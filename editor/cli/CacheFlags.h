#pragma once

#include "Commands.h"

#include "mrt/precompute/ModulePrecompute.h"

#include <CLI/CLI.hpp>

namespace mrt::cli {

/// Register --cache-dir, --kmax and --samples on a subcommand that uses the module cache.
void addCacheFlags(CLI::App& command, CacheOptions& options);

/// The cache folder the options name (flag, else $MRT_CACHE_DIR, else per-user).
std::string cacheDirectory(const CacheOptions& options);

/// Precompute settings from the options, for a tessellation and cell size.
PrecomputeSettings precomputeSettings(const CacheOptions& options, int resolution,
                                      double cellSize);

} // namespace mrt::cli
