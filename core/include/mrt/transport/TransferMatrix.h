#pragma once

#include <cstdint>
#include <vector>

namespace mrt {

class LevelMesh;
class RayScene;

/// How the transfer matrix was built: what it cost and how sparse it is.
struct TransferStats {
    std::size_t nonZeros = 0;       ///< stored entries (both triangles)
    std::size_t cellPairs = 0;      ///< unordered cell pairs that exchange light
    std::size_t tracedPairs = 0;    ///< vertex pairs whose visibility needed rays
    std::size_t rays = 0;           ///< visibility rays cast
};

/// The symmetric matrix G_ij = A_i F_ij V_ij (m^2) between all lighting vertices of a level:
/// exact unoccluded form factors between the vertices' patches (closed form within one cell
/// and between neighbouring cells, 2x2 Gauss farther away) times the fraction V_ij of
/// rays between the patches that are not blocked (16 between neighbouring cells, 4 farther).
/// Stored as CSR, both triangles.
/// Gathering: e_ind,i = (1 / A_i) sum_j G_ij b_j.
class TransferMatrix {
public:
    /// Build for a level. Visibility within one cell is 1 (a cell is convex); between cells
    /// it comes from CellVisibility and, where that cannot decide, from rays in `scene`.
    TransferMatrix(const LevelMesh& mesh, const RayScene& scene);
    /// Build for one module alone (no rays needed: a cell is convex).
    explicit TransferMatrix(const LevelMesh& mesh);

    /// Upper bound on the bytes a build for this level needs at its peak, from the vertex
    /// pairs of cells that may see each other (about half of them face each other and are
    /// stored). Cheap: lets a caller refuse a level before memory runs out.
    static std::size_t peakBytesBound(const LevelMesh& mesh);

    std::size_t size() const { return m_rowStart.size() - 1; }
    const std::vector<std::uint64_t>& rowStart() const { return m_rowStart; }
    const std::vector<std::uint32_t>& columns() const { return m_columns; }
    const std::vector<float>& values() const { return m_values; }
    const TransferStats& stats() const { return m_stats; }
    /// Patch areas A_i.
    const std::vector<double>& areas() const { return m_areas; }

    /// y = G x (deterministic: each row is summed by one thread in column order).
    void multiply(const std::vector<double>& x, std::vector<double>& y) const;
    /// F_ij = G_ij / A_i summed over j: the fraction of vertex i's hemisphere that sees surfaces.
    double rowSum(std::size_t i) const;
    /// G_ij, or 0 when not stored.
    double entry(std::size_t i, std::size_t j) const;

private:
    void build(const LevelMesh& mesh, const RayScene* scene);

    std::vector<std::uint64_t> m_rowStart;
    std::vector<std::uint32_t> m_columns;
    std::vector<float> m_values;
    std::vector<double> m_areas;
    TransferStats m_stats;
};

} // namespace mrt
