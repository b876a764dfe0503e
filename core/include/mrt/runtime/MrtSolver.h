#pragma once

#include "mrt/geometry/LevelMesh.h"
#include "mrt/precompute/ModuleCache.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace mrt {

/// Stage timings of one relight, milliseconds.
struct MrtTimings {
    double project = 0;     ///< w = B_d+ e_d for every module
    double reconstruct = 0; ///< e_ind = B_ind w for every module
};

/// The modular runtime: each module's indirect light from its own direct light through its
/// cached basis, w = B_d+ e_d, e_ind = B_ind w, in float. Modules of the same variant are
/// batched into one matrix product. Light between modules joins with the interface operators.
class MrtSolver {
public:
    /// Operators for every cell of `level` (meshed as `mesh`), taken from `cache`.
    /// k is clamped to what each variant's basis holds; see usedK().
    MrtSolver(const Level& level, const LevelMesh& mesh, ModuleCache& cache, BasisType basis,
              int k, const CacheLog& log = {});

    BasisType basisType() const { return m_basis; }
    int requestedK() const { return m_requestedK; }
    /// The smallest k any module runs with (its basis may hold fewer than requested).
    int usedK() const { return m_usedK; }
    /// Distinct module variants (type + albedos) in the level.
    int variantCount() const { return static_cast<int>(m_groups.size()); }

    /// Indirect irradiance at every vertex from the direct irradiance at every vertex.
    std::vector<Vec3> relight(const std::vector<Vec3>& direct, MrtTimings* timings = nullptr) const;

private:
    /// The cells of one variant and its float operators per channel.
    struct Group {
        std::shared_ptr<const PrecomputedModule> module;
        std::vector<int> cells;
        int channels = 1;
        std::array<Eigen::MatrixXf, 3> coeffFromDirect;   ///< k x n
        std::array<Eigen::MatrixXf, 3> indirectFromCoeff; ///< n x k
    };

    const LevelMesh& m_mesh;
    BasisType m_basis;
    int m_requestedK;
    int m_usedK;
    std::vector<Group> m_groups;
};

} // namespace mrt
