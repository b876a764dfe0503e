#pragma once

#include "mrt/geometry/AxisRect.h"
#include "mrt/geometry/ModuleType.h"
#include "mrt/level/Level.h"

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace mrt {

/// Default tessellation: quads per face edge. 8 gives 0.5 m vertex spacing in a 4 m cell
/// (81 vertices per face, 405 for a dead end): fine enough that indirect light, which
/// varies slowly, is smooth under bilinear interpolation, coarse enough that a 16x16 maze
/// (~75k vertices) has a reference solve of minutes and a module basis of a few hundred rows.
inline constexpr int kDefaultResolution = 8;
inline constexpr int kMaxResolution = 64;

/// One face of a module: a wall, the floor or the ceiling, in the module's local frame.
struct ModuleFace {
    SurfaceGroup group = SurfaceGroup::Floor;
    std::optional<Side> side; ///< the side a wall closes (local frame); empty for floor/ceiling
    AxisRect rect;            ///< the whole face, facing into the cell
    int firstVertex = 0;      ///< index of the face's first vertex; (res+1)^2 follow
};

/// A lighting vertex: lighting lives here and is interpolated across triangles.
struct ModuleVertex {
    Vec3 position;              ///< local frame, metres, cell spans [0, s]^3
    Vec3 normal;                ///< unit, pointing into the cell
    double area = 0;            ///< the vertex's share of its face's quads, m^2
    SurfaceGroup group = SurfaceGroup::Floor;
    int face = 0;               ///< index into ModuleMesh::faces()
    AxisRect patch;             ///< the vertex's share of the face (clipped to the face)
};

/// The surfaces of one module type, tessellated, in its local frame (rotation 0).
/// Vertex order is fixed by type and resolution: precomputed transport indexes it.
class ModuleMesh {
public:
    ModuleMesh(ModuleType type, int resolution, double cellSize);

    ModuleType type() const { return m_type; }
    int resolution() const { return m_resolution; }
    double cellSize() const { return m_cellSize; }
    const std::vector<ModuleFace>& faces() const { return m_faces; }
    const std::vector<ModuleVertex>& vertices() const { return m_vertices; }
    /// Triangles as local vertex indices, counter-clockwise seen from inside the cell.
    const std::vector<std::array<std::uint32_t, 3>>& triangles() const { return m_triangles; }

private:
    void addFace(SurfaceGroup group, std::optional<Side> side, int axis, int sign, double plane);

    ModuleType m_type;
    int m_resolution;
    double m_cellSize;
    std::vector<ModuleFace> m_faces;
    std::vector<ModuleVertex> m_vertices;
    std::vector<std::array<std::uint32_t, 3>> m_triangles;
};

/// Rigid transform of a placed module: rotation about the cell's vertical axis (clockwise
/// seen from above, 90 maps north to east), then translation to the cell (x, z).
struct ModulePlacement {
    int cellX = 0;
    int cellZ = 0;
    int rotation = 0;
    double cellSize = 4.0;

    Vec3 worldFromModulePoint(const Vec3& local) const;
    Vec3 worldFromModuleDirection(const Vec3& local) const;
    AxisRect worldFromModuleRect(const AxisRect& local) const;
};

} // namespace mrt
