#pragma once

#include "mrt/precompute/ModuleCache.h"
#include "mrt/util/Result.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace mrt {

/// Version of the probe precompute; bump it when the operators below change meaning.
inline constexpr std::uint32_t kProbeOperatorVersion = 1;

/// How a probe sees the light that its own cell's surfaces reflect of their direct light,
/// rho e_d (the rest, the indirect light and what enters through the openings, always goes
/// through the basis coefficients and the interface fields).
enum class ProbeDirect {
    /// S (rho . e_d) from every vertex of each lit cell: exact, but a product as deep as the
    /// module's vertices (300 to 400) per lit cell and channel.
    Exact,
    /// S rho B_d w0, with w0 = B_d+ e_d the cell's projected direct light: what the basis
    /// keeps of it, k deep (CEDEC's probes, which read basis coefficients only).
    Basis,
};

/// "exact" / "basis", and back (nothing for another name).
const char* probeDirectName(ProbeDirect direct);
std::optional<ProbeDirect> probeDirectFromName(const std::string& name);

/// Settings of the light probes of every module.
struct ProbeSettings {
    /// Probes per cell edge: grid^3 per cell on a lattice, 1 to 16. Between probes the
    /// error is interpolation: on levels/maze8.json (resolution 8) grid 3 gives rel_rmse
    /// 0.125 at scattered points, grid 4 0.084 (ProbeAccuracy.SampleLevels).
    int grid = 4;
    /// Distance of the outer probe layers from the cell's faces, as a fraction of the cell
    /// (in (0, 0.5)); between them the layers are evenly spaced. 0: 1 / (2 grid), a uniform
    /// lattice across cells. No probe lies on (or in) a wall, floor or ceiling.
    double inset = 0;
    /// Not part of the precomputed operators (folded when LightProbes is built).
    ProbeDirect direct = ProbeDirect::Exact;

    double insetFraction() const { return inset > 0 ? inset : 0.5 / grid; }
    /// Where lattice index i (0 .. grid - 1) lies along an axis of the cell, as a fraction.
    double coordinate(int i) const {
        return grid == 1 ? 0.5 : insetFraction() + i * (1 - 2 * insetFraction()) / (grid - 1);
    }
};

/// Probe operators of one module type in its local frame (rotation 0), independent of
/// albedo. Rows are (probe slot * 9 + SH coefficient), probe slot = (iy * grid + iz) * grid
/// + ix; values are irradiance SH (see SphericalHarmonics.h), W/m^2.
struct ProbeTypeOperators {
    /// S: radiosity at the module's vertices (W/m^2, interpolated across triangles as the
    /// renderer shows it, radiance b / pi) -> the probes' irradiance SH of the module's own
    /// surfaces. A cell is convex, so every probe sees every surface unoccluded.
    Eigen::MatrixXd shFromRadiosity;
    /// V_E: coefficients of the light field entering through local side E (on the interface
    /// basis U_f, InterfaceField.h) -> the probes' irradiance SH of what they see through that
    /// opening. Empty where E is a wall.
    std::array<Eigen::MatrixXd, 4> shFromField;
};

/// Probe operators of the five module types, for one resolution and cell size.
struct ProbeOperators {
    ProbeSettings settings;
    int resolution = 0;
    double cellSize = 0;
    int fieldBasis = 0; ///< f, columns of shFromField
    std::array<ProbeTypeOperators, kModuleTypeCount> types;

    int probesPerCell() const { return settings.grid * settings.grid * settings.grid; }
    /// Local-frame position of probe `slot` (metres, inside [0, s]^3).
    Vec3 probePosition(int slot) const;
};

/// Probe slot of lattice index (ix, iy, iz) in a cell of `grid` probes per edge.
constexpr int probeSlot(int ix, int iy, int iz, int grid) { return (iy * grid + iz) * grid + ix; }

/// Precompute the probe operators of all module types (deterministic, under a second).
ProbeOperators computeProbeOperators(int resolution, double cellSize,
                                     const InterfaceOperators& interfaces,
                                     const ProbeSettings& settings);

/// The full-bin view through open side E of a module type's probes: (probes * 9) x bins,
/// field radiance per bin (W/m^2/sr) -> irradiance SH. Exposed for tests; reduce with U_f.
Eigen::MatrixXd computeProbeFieldBinOperator(double cellSize, Side side,
                                             const InterfaceSettings& interfaces,
                                             const ProbeSettings& settings);

/// Key of the probe operators: everything they depend on (resolution, cell size, interface
/// settings, probe settings, versions).
std::uint64_t probeOperatorKey(const PrecomputeSettings& precompute, const ProbeSettings& probes);

/// Cache file of the probe operators in `cache`'s folder: "probes-r<resolution>.mrtc" for the
/// default settings, "probes-r<resolution>-g<grid>-i<inset in 1/1000>.mrtc" for others.
std::string probeOperatorPath(const ModuleCache& cache, const ProbeSettings& probes);

/// Write / read the probe operators (header checked as for module caches).
Status writeProbeOperatorFile(const std::string& path, const ProbeOperators& ops,
                              std::uint64_t key);
Result<ProbeOperators> readProbeOperatorFile(const std::string& path, std::uint64_t expectedKey);

/// The probe operators of `cache`'s resolution and cell size: from memory (kept for the
/// life of the process per file and key), from disk, or computed (with the cache's interface
/// operators) and stored. Never fails: a file that cannot be read or written only costs time
/// and says so through `log`. Thread-safe.
std::shared_ptr<const ProbeOperators> probeOperators(ModuleCache& cache,
                                                     const ProbeSettings& probes,
                                                     const CacheLog& log = {});

} // namespace mrt
