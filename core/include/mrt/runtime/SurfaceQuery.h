#pragma once

#include "mrt/geometry/LevelMesh.h"
#include "mrt/util/Result.h"

#include <array>
#include <optional>
#include <vector>

namespace mrt {

/// How far a query point may lie off a surface (or beyond its edges), as a fraction of the
/// cell size: 4 mm in a 4 m cell.
inline constexpr double kSurfaceQueryTolerance = 1e-3;

/// A point on one face of one placed module, with the four vertices of the face's grid
/// around it and their bilinear weights (they sum to 1).
struct SurfacePoint {
    int cell = -1;                   ///< index into Level::cells
    int face = -1;                   ///< index into the cell's ModuleMesh::faces()
    std::array<int, 4> vertices{};   ///< LevelMesh vertex indices
    std::array<double, 4> weights{}; ///< bilinear weights of those vertices
};

/// Find the face that contains world point `point` and faces along `normal` (any length;
/// it must match the face's normal, which points into the cell). On a boundary shared by two
/// cells the lower cell index wins. An error says why no surface is there.
Result<SurfacePoint> locateSurfacePoint(const LevelMesh& mesh, const Vec3& point,
                                        const Vec3& normal);

/// The per-vertex `values` interpolated at a located point.
Vec3 interpolateAt(const SurfacePoint& at, const std::vector<Vec3>& values);

/// Per-vertex `values` (one per mesh vertex) interpolated bilinearly at a world point on a
/// surface facing along `normal`.
Result<Vec3> surfaceValue(const LevelMesh& mesh, const std::vector<Vec3>& values, const Vec3& point,
                          const Vec3& normal);

/// Area-weighted mean of per-vertex `values` over the surfaces of cell `cell` (index into
/// Level::cells), or over one surface group of it.
Vec3 cellMean(const LevelMesh& mesh, const std::vector<Vec3>& values, int cell,
              std::optional<SurfaceGroup> group = std::nullopt);

} // namespace mrt
