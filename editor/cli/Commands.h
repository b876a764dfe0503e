#pragma once

#include "mrt/level/Level.h"
#include "mrt/precompute/InterfaceField.h"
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
    int fieldPositions = InterfaceSettings{}.positions;   ///< field: position bins per edge
    int fieldDirections = InterfaceSettings{}.directions; ///< field: direction bins per edge
    int fieldBasis = InterfaceSettings{}.basis;           ///< field: SVD basis size
    int bounces = 0; ///< in-module bounces of the transfer: 0 all (direct inversion)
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
    int depth = 2;
    bool noCarry = false; ///< MRT: cut free flight off at `depth` (CEDEC's truncation)
    double bounceTolerance = 1e-3; ///< MRT bounce loop: stop when the fields change less
    std::string probeDirect = "exact"; ///< probes: their cell's direct light, exact or basis
    std::string reconstruct = "fp32";  ///< MRT: the reconstruction's arithmetic, fp32 or bf16
    std::string project = "fp32";      ///< MRT: the projection's arithmetic, fp32 or bf16
    bool compare = false; ///< also run the reference and report the error
    CacheOptions cache;
};

/// Options of `mrt bench`.
struct BenchOptions {
    bool quick = false;        ///< CI smoke: fewer levels, configurations and repeats
    /// Timed repeats per configuration; 0: 15 with quick, else 60. The edit-latency loop runs
    /// at most this many too (a sanitizer build runs the smoke with 1: same paths, no timing).
    int repeats = 0;
    std::string outDir = "bench-out";
    std::string levelsDir;     ///< where the sample levels are (default: the source tree's)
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

/// Options of `mrt render` (built with MRT_BUILD_EDITOR).
struct RenderOptions {
    std::string level;
    std::string output;
    unsigned width = 1280, height = 720;
    std::string view = "full";          ///< full, direct, indirect, albedo, error, wireframe
    std::vector<float> cameraPos;       ///< empty: frame the level from above at an angle
    std::vector<float> cameraTarget;    ///< empty: the level's centre
    double exposure = 1.0;
    int shadowMapSize = 512;
    bool noOverlay = false;             ///< no grid, no light gizmos
    bool validation = false;            ///< enable the Vulkan validation layer
    // Relight settings; unset values come from the level's settings, then the defaults.
    std::string method;                 ///< "mrt" or "reference"
    int resolution = 0;
    int k = 0;
    int depth = -1;
    bool noCarry = false;
    std::string basis;
    double tolerance = 0;
    std::string probeDirect; ///< "exact" or "basis" (light probes)
    std::string reconstruct; ///< "fp32" or "bf16" (MRT reconstruction)
    std::string project;     ///< "fp32" or "bf16" (MRT projection)
};

/// Options of `mrt script`.
struct ScriptCommandOptions {
    std::vector<std::string> files;
    std::string outputDir; ///< empty: saves go beside each script; else here (one folder per script)
};

/// The tessellation to use: the flag (when > 0), else the level's settings.resolution, else
/// the default; `path` names the file in errors.
Result<int> levelResolution(const Level& level, int flag, const std::string& path);

int runValidate(const ValidateOptions& options);
int runScript(const ScriptCommandOptions& options);
int runSolve(const SolveOptions& options);
int runPrecompute(const PrecomputeOptions& options);
int runBench(const BenchOptions& options);
int runRender(const RenderOptions& options);

} // namespace mrt::cli
