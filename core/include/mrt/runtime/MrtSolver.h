#pragma once

#include "mrt/geometry/LevelMesh.h"
#include "mrt/precompute/ModuleCache.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace mrt {

/// Deepest light propagation between modules: light crossing up to this many - 1 empty cells.
inline constexpr int kMaxMrtDepth = 4;

/// Settings of the modular solve.
struct MrtSettings {
    BasisType basis = BasisType::Hybrid;
    int k = 16;              ///< basis vectors per module (clamped to what each basis holds)
    /// 0: each module alone; 1: neighbours; 2: also two cells away, across one cell without
    /// touching it (CEDEC's choice); 3, 4: across two or three cells.
    int depth = 2;
    double tolerance = 1e-4; ///< stop the bounce loop when the field changes less than this
    int maxIterations = 100;
};

/// Stage timings of one relight, milliseconds.
struct MrtTimings {
    double project = 0;     ///< w = B_d+ e_d and the direct light's outgoing fields
    double propagate = 0;   ///< the bounce loop between modules
    double reconstruct = 0; ///< e_ind = B_ind w + injected light, at every vertex
};

/// Result of one relight.
struct MrtResult {
    std::vector<Vec3> indirect; ///< W/m^2 per vertex: all light but the direct
    MrtTimings timings;
    int iterations = 0;         ///< bounce-loop iterations (0 at depth 0)
    bool converged = true;
    /// Final basis coefficients w of each cell, [cell * 3 + channel] (k of the cell's variant):
    /// its direct light plus all light it received, projected (what probes read).
    std::vector<Eigen::VectorXf> coefficients;
    /// Final incoming light field coefficients, [(cell * 3 + channel) * 4 + local side]; empty
    /// where the side is a wall or nothing arrives (depth 0).
    std::vector<Eigen::VectorXf> incomingFields;
};

/// The modular runtime (DESIGN.md section 2). Per module, w = B_d+ e_d and
/// e_ind = B_ind w. Between modules, each open side carries a light field on the interface
/// basis: a module sends Pout of its radiosity (direct part exactly, indirect through the
/// basis), the neighbour receives it (the field is in the receiver's frame), and what lands
/// on its surfaces (Pin) acts as new direct light, projected by its basis; at depth 2 light
/// also crosses one cell without touching it (Pthrough) to the module beyond. A loop repeats
/// the exchange (one more bounce between modules each time) until the fields change less
/// than the tolerance. Operators are composed per module variant and side at construction;
/// the links between cells are the pair operators (identity for neighbours, Pthrough for
/// two cells away). Float arithmetic on double precomputes.
class MrtSolver {
public:
    MrtSolver(const Level& level, const LevelMesh& mesh, ModuleCache& cache,
              const MrtSettings& settings, const CacheLog& log = {});

    const MrtSettings& settings() const { return m_settings; }
    /// The smallest k any module runs with (its basis may hold fewer than requested).
    int usedK() const { return m_usedK; }
    /// Distinct module variants (type + albedos) in the level.
    int variantCount() const { return static_cast<int>(m_groups.size()); }
    /// Ordered module pairs that exchange light: neighbours and (depth 2) two cells away.
    int neighbourLinks() const { return static_cast<int>(m_neighbourLinks.size()); }
    int throughLinks() const { return static_cast<int>(m_throughLinks.size()); }

    /// Indirect irradiance at every vertex from the direct irradiance at every vertex.
    MrtResult relight(const std::vector<Vec3>& direct) const;

private:
    /// Float operators of one variant and colour channel.
    struct Channel {
        Eigen::MatrixXf coeffFromDirect;                 ///< P = B_d+, k x n
        Eigen::MatrixXf indirectFromCoeff;               ///< R = B_ind, n x k
        std::array<Eigen::MatrixXf, 4> fieldFromDirect;  ///< Q_X = Pout_X rho, f x n
        std::array<Eigen::MatrixXf, 4> fieldFromCoeff;   ///< G_X = Q_X R, f x k
        std::array<Eigen::MatrixXf, 4> coeffFromField;   ///< J_E = P Pin_E, k x f
        /// K[E][X] = Q_X Pin_E: injected light reflected once, f x f.
        std::array<std::array<Eigen::MatrixXf, 4>, 4> fieldFromField;
    };
    /// The cells of one variant and its operators.
    struct Group {
        std::shared_ptr<const PrecomputedModule> module;
        int k = 0;
        SideSet open; ///< local open sides
        std::array<Channel, 3> channels; ///< a grey variant fills [0] for all three
        std::array<Eigen::MatrixXf, 4> irradianceFromField; ///< Pin_E, n x f
    };
    /// A cell: its group and how its local sides map to the world.
    struct CellInfo {
        int group = 0;
        int rotation = 0;
    };
    /// Light leaving cell `from` through local side `fromSide` arrives in cell `to` through
    /// its local side `toSide`, unchanged (neighbours, turn = -1) or across cells between
    /// (`turn` indexes the composed through operator).
    struct Link {
        int from = 0, fromSide = 0, to = 0, toSide = 0, turn = -1;
    };

    const Channel& channel(const Group& g, int c) const {
        return g.channels[g.module->grey ? 0 : c];
    }

    const LevelMesh& m_mesh;
    MrtSettings m_settings;
    int m_usedK = 0;
    int m_fieldSize = 0;
    std::shared_ptr<const InterfaceOperators> m_interfaces;
    std::vector<Eigen::MatrixXf> m_composed; ///< through operators per turn sequence, f x f
    std::vector<Group> m_groups;
    std::vector<CellInfo> m_cells;
    std::vector<Link> m_neighbourLinks;
    std::vector<Link> m_throughLinks;
};

} // namespace mrt
