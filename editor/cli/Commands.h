#pragma once

#include "mrt/level/Level.h"
#include "mrt/util/Result.h"

#include <string>
#include <vector>

namespace mrt::cli {

/// Options of `mrt validate`.
struct ValidateOptions {
    std::string level;
};

/// Where precomputed module operators are kept and how they are built (every command that
/// uses the cache takes these).
struct CacheOptions {
    std::string dir;     ///< empty: $MRT_CACHE_DIR, else the per-user cache folder
    int kMax = 64;       ///< basis vectors precomputed per module
    int samples = 2520;  ///< light samples of the prior, summed over the five types
};

/// Options of `mrt solve`.
struct SolveOptions {
    std::string level;
    std::string method = "reference";
    bool json = false;
    std::string plyPath;  ///< empty: no PLY
    int resolution = 0;   ///< 0: from the level's settings, else the default
    double tolerance = 1e-4;
    // MRT
    int k = 16;
    std::string basis = "hybrid";
    int depth = 0;
    bool compare = false; ///< also run the reference and report the error
    CacheOptions cache;
};

/// Options of `mrt precompute`.
struct PrecomputeOptions {
    std::vector<std::string> types; ///< empty: all five
    std::string level;              ///< precompute the variants this level uses instead
    int resolution = 0;
    double cellSize = 4.0;
    bool force = false;             ///< recompute even when the cache is valid
    bool json = false;
    CacheOptions cache;
};

/// The tessellation to use: the flag (when > 0), else the level's settings.resolution, else
/// the default; `path` names the file in errors.
Result<int> levelResolution(const Level& level, int flag, const std::string& path);

int runValidate(const ValidateOptions& options);
int runSolve(const SolveOptions& options);
int runPrecompute(const PrecomputeOptions& options);

} // namespace mrt::cli
