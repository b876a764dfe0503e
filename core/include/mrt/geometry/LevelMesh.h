#pragma once

#include "mrt/geometry/LevelGrid.h"
#include "mrt/geometry/ModuleMesh.h"
#include "mrt/level/Level.h"

#include <array>
#include <memory>
#include <vector>

namespace mrt {

/// A lighting vertex of the assembled level, in world space.
struct LevelVertex {
    Vec3 position;
    Vec3 normal;       ///< unit, into the cell
    double area = 0;   ///< m^2
    Vec3 albedo;       ///< RGB in [0, 1)
    SurfaceGroup group = SurfaceGroup::Floor;
    int cell = 0;      ///< index into Level::cells
    int local = 0;     ///< index into the cell's ModuleMesh::vertices()
    AxisRect patch;    ///< world-space patch the vertex stands for
    AxisRect localPatch; ///< the same patch in the module frame (rotation-independent)
};

/// The whole level as one mesh: every placed module's vertices, in cell order, with their
/// cell and local index so per-module operators can address them.
class LevelMesh {
public:
    LevelMesh(const Level& level, int resolution);

    int resolution() const { return m_resolution; }
    double cellSize() const { return m_cellSize; }
    const LevelGrid& grid() const { return m_grid; }
    const std::vector<LevelVertex>& vertices() const { return m_vertices; }
    const std::vector<std::array<std::uint32_t, 3>>& triangles() const { return m_triangles; }
    /// First vertex of cell c; its vertices are [cellFirstVertex(c), cellFirstVertex(c + 1)).
    int cellFirstVertex(int cell) const { return m_cellFirst[cell]; }
    int cellVertexCount(int cell) const { return m_cellFirst[cell + 1] - m_cellFirst[cell]; }
    int cellCount() const { return static_cast<int>(m_cellFirst.size()) - 1; }
    const ModulePlacement& placement(int cell) const { return m_placements[cell]; }
    /// The local-frame mesh of a module type at this resolution.
    const ModuleMesh& moduleMesh(ModuleType type) const;

private:
    int m_resolution;
    double m_cellSize;
    LevelGrid m_grid;
    std::array<std::unique_ptr<ModuleMesh>, kModuleTypeCount> m_modules;
    std::vector<LevelVertex> m_vertices;
    std::vector<std::array<std::uint32_t, 3>> m_triangles;
    std::vector<int> m_cellFirst;
    std::vector<ModulePlacement> m_placements;
};

} // namespace mrt
