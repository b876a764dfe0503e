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
    // The patch a vertex stands for is LevelMesh::patch: kept out of here, the vertex is
    // half the size, and a level's mesh (copied and moved by layout edits) with it.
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
    /// First triangle of cell c in triangles(); the cell's triangles follow in its module's
    /// order (ModuleMesh::triangles()), so a module-local triangle t is this + t.
    int cellFirstTriangle(int cell) const { return m_cellFirstTriangle[cell]; }
    int cellCount() const { return static_cast<int>(m_cellFirst.size()) - 1; }
    const ModulePlacement& placement(int cell) const { return m_placements[cell]; }
    /// The local-frame mesh of a module type at this resolution.
    const ModuleMesh& moduleMesh(ModuleType type) const;
    /// The patch vertex i stands for, in the module frame (rotation-independent) and in
    /// world space.
    const AxisRect& localPatch(std::size_t i) const {
        const LevelVertex& v = m_vertices[i];
        return moduleMesh(m_keys[static_cast<std::size_t>(v.cell)].module)
            .vertices()[static_cast<std::size_t>(v.local)]
            .patch;
    }
    AxisRect patch(std::size_t i) const {
        return m_placements[static_cast<std::size_t>(m_vertices[i].cell)].worldFromModuleRect(
            localPatch(i));
    }

    /// For each cell of `level`, the index in this mesh of the same cell (same position,
    /// module, rotation and albedo: identical vertices), or -1. What a layout edit kept.
    std::vector<int> unchangedCells(const Level& level) const;
    /// Make this the mesh of `level` (same cell size; the resolution stays), writing only the
    /// cells that changed: in place when every kept cell keeps its index and every rewritten
    /// one its size (a rotation, a same-type swap, cells appended), else by sliding the kept
    /// ranges after the edit to their new offsets (an erase, an insert, a resized cell). Equal to LevelMesh(level, resolution()) afterwards. Returns what
    /// unchangedCells(level) returned before the update.
    std::vector<int> update(const Level& level);

private:
    /// The inputs a cell's vertices depend on: equal keys, identical vertices.
    struct CellKey {
        int x = 0, z = 0;
        ModuleType module = ModuleType::Cross;
        int rotation = 0;
        Vec3 floor, ceiling, wall;
        bool operator==(const CellKey&) const = default;
    };
    CellKey keyOf(const Level& level, const Cell& cell) const;
    /// Write cell c's vertices and triangles at the offsets m_cellFirst / m_cellFirstTriangle
    /// hold for it.
    void writeCell(const Level& level, int c);
    /// Offsets, placements and keys of every cell of `level`, with storage sized for them
    /// (or for at least the given counts, while kept ranges still slide into place).
    void layOut(const Level& level, std::size_t minVertices = 0, std::size_t minTriangles = 0);

    int m_resolution;
    double m_cellSize;
    LevelGrid m_grid;
    std::array<std::unique_ptr<ModuleMesh>, kModuleTypeCount> m_modules;
    std::vector<LevelVertex> m_vertices;
    std::vector<std::array<std::uint32_t, 3>> m_triangles;
    std::vector<int> m_cellFirst;
    std::vector<int> m_cellFirstTriangle;
    std::vector<ModulePlacement> m_placements;
    std::vector<CellKey> m_keys;
    /// The arrays before the last update that moved cells: reused by the next one.
    std::vector<LevelVertex> m_spareVertices;
    std::vector<std::array<std::uint32_t, 3>> m_spareTriangles;
};

} // namespace mrt
