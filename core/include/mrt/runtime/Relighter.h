#pragma once

#include "mrt/geometry/LevelMesh.h"
#include "mrt/level/Level.h"
#include "mrt/precompute/ProbeOperators.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/util/Result.h"

#include <memory>
#include <string>
#include <vector>

namespace mrt {

class LightProbes;

/// Which solver lights a level.
enum class RelightMethod : std::uint8_t {
    Reference = 0, ///< global solve, ground truth, seconds to minutes
    Mrt = 1,       ///< modular radiance transfer from cached per-module operators, milliseconds
};

/// Settings of a relight. Read from a level's "settings", a script's relight step or CLI flags.
struct RelightSettings {
    RelightMethod method = RelightMethod::Mrt;
    int resolution = 0;           ///< quads per face edge; 0: kDefaultResolution
    int k = 16;                   ///< basis size per module (MRT)
    int depth = 2;                ///< propagation depth between modules, 0..4 (MRT)
    bool carry = true;            ///< MRT: send light on past `depth` (MrtSettings::carry)
    std::string basis = "hybrid"; ///< "hybrid", "direct" or "indirect" (MRT)
    double tolerance = 1e-4;      ///< relative tolerance of the reference solve
    double bounceTolerance = 1e-3; ///< MRT: stop the bounce loop at this relative change
    /// MRT: after an edit, update only the cells the change reaches, from the last answer's
    /// bounce-loop state (MrtSolver::update); off: relight the whole level every time.
    bool localUpdate = true;
    double updateTolerance = 1e-4; ///< MRT: MrtSettings::updateTolerance
    /// Light probes: how they see their cell's reflected direct light, "exact" or "basis"
    /// (ProbeDirect in ProbeOperators.h: basis is 2-4x faster, and less accurate).
    std::string probeDirect = "exact";
    /// MRT: the reconstruction's arithmetic, "fp32" or "bf16" (MrtSettings::reconstruct).
    std::string reconstruct = "fp32";
    /// MRT: the projection's arithmetic, "fp32" or "bf16" (MrtSettings::project).
    std::string project = "fp32";
    std::string cacheDir;         ///< MRT cache directory; empty: MRT_CACHE_DIR, else per-user
};

/// Overlay the keys of `json` ("method", "resolution", "k", "depth", "carry", "basis",
/// "tolerance", "bounce_tolerance", "local_update", "update_tolerance", "probe_direct",
/// "reconstruct", "project")
/// onto `base`. Unknown keys are ignored (a level's settings hold other things too); a known
/// key with a bad value is an error naming `context` and the key.
Result<RelightSettings> relightSettingsFromJson(const Json& json, const std::string& context,
                                                RelightSettings base = {});

/// The modular solver's settings of a relight; an error for an unknown basis name.
Result<MrtSettings> mrtSettingsOf(const RelightSettings& settings);
/// The light probes' settings of a relight (defaults but for `direct`); an error for an
/// unknown probe_direct name.
Result<ProbeSettings> probeSettingsOf(const RelightSettings& settings);

/// Vertex lighting of a level: what the renderer, scripts and probes read.
struct LevelLighting {
    std::shared_ptr<const LevelMesh> mesh;
    std::vector<Vec3> direct;   ///< direct irradiance per vertex, W/m^2 RGB (with shadows)
    std::vector<Vec3> indirect; ///< indirect irradiance per vertex, W/m^2 RGB
    double milliseconds = 0;    ///< wall time of the relight
    RelightMethod method = RelightMethod::Mrt;
    int k = 0;                  ///< basis size MRT ran with (clamped to what the bases hold)
    int depth = 0;              ///< propagation depth MRT ran with
    int iterations = 0;         ///< MRT bounce-loop iterations between modules
    Json stages = Json::object(); ///< wall time per stage, ms ("mesh", "direct", "project", ...)
    /// Light probes (SH9 irradiance) for dynamic objects, after this relight; null when the
    /// level has no objects (the plan skips them) or for the reference method. Never changed
    /// after it is handed out.
    std::shared_ptr<const LightProbes> probes;
    /// The simulation plan: what ran, what was skipped and why ("channels", "probes",
    /// "layout", "direct", "solver", "bounce", "skipped"). Every skip is exact.
    Json plan = Json::object();
};

/// Lights levels again and again, keeping what it can between calls, so the editor and
/// scripts relight after every edit at the cost of what changed: the mesh, ray scene and
/// solver while the layout and settings stay; each light's direct contribution (on the cells
/// it can reach) while that light stays; everything when nothing changed. The result equals a
/// fresh relight bit for bit. Not thread-safe: one owner calls it.
class Relighter {
public:
    Relighter();
    ~Relighter();
    Relighter(const Relighter&) = delete;
    Relighter& operator=(const Relighter&) = delete;

    /// Light `level` with `settings`. Errors (bad settings, a level too large for the
    /// reference, an unreadable cache) come back as messages, never as crashes.
    Result<std::shared_ptr<const LevelLighting>> relight(const Level& level,
                                                         const RelightSettings& settings);

private:
    struct State;
    std::unique_ptr<State> m_state;
};

} // namespace mrt
