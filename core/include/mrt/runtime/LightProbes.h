#pragma once

#include "mrt/geometry/LevelMesh.h"
#include "mrt/precompute/ProbeOperators.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/runtime/Relighter.h"
#include "mrt/runtime/SphericalHarmonics.h"
#include "mrt/util/Result.h"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <optional>
#include <vector>

namespace mrt {

/// Up to eight probes and weights (summing to 1) whose SH blend to the lighting at a point.
struct ProbeBlend {
    int count = 0;
    std::array<int, 8> probes{};    ///< indices into LightProbes
    std::array<float, 8> weights{}; ///< trilinear weights, renormalised over the probes used
};

/// Light probes of a level (DESIGN.md section 2): per cell a grid^3 lattice of probes, each
/// holding SH9 irradiance per RGB channel (convention in SphericalHarmonics.h) of all the
/// light the level's surfaces send to it: its own module's surfaces and, through each open
/// side, the incoming interface field. Light sources themselves are not in the probes: a
/// renderer adds the direct light of lights to dynamic objects itself (with its shadows).
///
/// update() is a few products per cell on the MRT result, with operators folded once at
/// construction per module variant and channel (local frame, rows = probe slot * 9 + SH):
///   sh = S (rho . e_d) + (S rho B_ind) w + sum_E (S rho Pin_E + V_E) c_E,
/// S and V_E from ProbeOperators; then each probe's SH is rotated to the world frame and put
/// in its world lattice slot (rotation permutes the lattice). Cells of one module type share
/// S, so their first product is one matrix-matrix product. Lookups interpolate trilinearly
/// over the level's probe lattice, across cell boundaries where the cells connect through
/// open sides; at a wall they use the cell's own probes only (see blendAt()).
class LightProbes {
public:
    /// Probes for `level` as `mesh` tessellates it, with operators from `cache` (computed and
    /// stored there on first use) for MRT run with `mrt` (its basis type and k). The mesh is
    /// not kept.
    LightProbes(const Level& level, const LevelMesh& mesh, ModuleCache& cache,
                const MrtSettings& mrt, const ProbeSettings& probes = {},
                const CacheLog& log = {});
    ~LightProbes();
    LightProbes(const LightProbes&) = delete;
    LightProbes& operator=(const LightProbes&) = delete;

    /// Update every probe after a relight: `result` is MrtSolver::relight(direct) of a solver
    /// built on the same level, mesh, cache and MRT settings; `direct` the per-vertex direct
    /// irradiance (W/m^2) passed to it. Deterministic; runs on the worker threads.
    void update(const MrtResult& result, const std::vector<Vec3>& direct);

    int probeCount() const { return m_cellCount * m_perCell; }
    int probesPerCell() const { return m_perCell; }
    int grid() const { return m_grid; }
    /// Probe i belongs to cell i / probesPerCell() (index into Level::cells) ...
    int probeCell(int probe) const { return probe / m_perCell; }
    /// ... and sits at this world position (metres).
    Vec3 probePosition(int probe) const;

    /// All probes' irradiance SH: 27 floats per probe, [probe * 27 + coefficient * 3 + channel],
    /// world frame, W/m^2 (a renderer uploads this as is).
    const std::vector<float>& shData() const { return m_sh; }
    /// Irradiance SH of one probe.
    Sh9Rgb sh(int probe) const;

    /// The probes to blend at world point `point`, or nothing outside every cell. Trilinear
    /// over the lattice of probe centres (ProbeSettings::coordinate in each cell); the 2x2 columns around the point
    /// may lie in up to four cells: a neighbour's probes count when the point's cell opens
    /// onto it (both sides open), a diagonal cell's when one of the two L-shaped paths to it
    /// does; the others are left out and the weights renormalised, so at a wall the point
    /// uses its own cell's probes (clamped), and across an opening the blend is continuous.
    /// Above the top / below the bottom probe layer the lookup clamps.
    std::optional<ProbeBlend> blendAt(const Vec3& point) const;
    /// Blended irradiance SH at a point.
    std::optional<Sh9Rgb> shAt(const Vec3& point) const;
    /// Irradiance (W/m^2 RGB, clamped at 0) of the surface lighting at `point` facing
    /// `normal` (any length), from the blended probes; nothing outside every cell.
    std::optional<Vec3> irradiance(const Vec3& point, const Vec3& normal) const;

    /// Wall time of the last update(), milliseconds.
    double lastUpdateMs() const { return m_lastUpdateMs; }

private:
    struct TypeOps;
    struct Channel;
    struct Group;
    struct CellInfo {
        int group = 0;
        int type = 0;
        int rotation = 0; ///< quarter turns
        int firstVertex = 0;
    };

    bool connected(int cell, Side side) const;
    /// Update cells m_order[begin, end) (each run of one module type is one product).
    void updateCells(std::size_t begin, std::size_t end, const MrtResult& result,
                     const std::vector<Vec3>& direct);

    /// Where the point at `u` (in cells along an axis) blends: two lattice corners as (cell
    /// offset from `cell`, index in the cell) and the weight of the second.
    struct AxisBlend {
        int offset[2] = {0, 0};
        int index[2] = {0, 0};
        double t = 0;
    };
    AxisBlend axisBlend(double u, int cell, bool clampToCell) const;

    ProbeSettings m_settings;
    int m_grid = 0, m_perCell = 0, m_cellCount = 0;
    double m_cellSize = 0;
    LevelGrid m_levelGrid;
    std::shared_ptr<const ProbeOperators> m_ops;
    std::vector<std::unique_ptr<TypeOps>> m_types; ///< per module type (null when unused)
    std::vector<std::unique_ptr<Group>> m_groups;  ///< per module variant
    std::vector<CellInfo> m_cells;
    std::vector<int> m_order; ///< cells sorted by module type (and variant)
    std::vector<std::pair<std::size_t, std::size_t>> m_tasks; ///< ranges of m_order to update
    /// Per quarter turn: world SH from local SH (9 x 9; dynamic, for SmallProduct.h), and
    /// local probe slot -> world slot.
    std::array<Eigen::MatrixXf, 4> m_rotateSh;
    std::array<std::vector<int>, 4> m_worldSlot;
    std::vector<float> m_sh;
    double m_lastUpdateMs = 0;
};

/// Light `level` by MRT with `settings` (resolution, k, depth, basis, tolerance, cache
/// folder, probe_direct, which replaces probes.direct; the method is ignored: probes follow
/// MRT) and fill its probes. What a script's
/// probe expectation reads; an editor keeps LightProbes next to its MrtSolver instead.
Result<std::shared_ptr<const LightProbes>> lightLevelProbes(const Level& level,
                                                            const RelightSettings& settings,
                                                            const ProbeSettings& probes = {});

} // namespace mrt
