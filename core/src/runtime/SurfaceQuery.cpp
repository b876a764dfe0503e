#include "mrt/runtime/SurfaceQuery.h"
#include "mrt/util/Text.h"

#include "mrt/util/Check.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mrt {
namespace {

/// The inverse of a placement's rotation, about the cell centre, for a point relative to the
/// cell's corner: module frame from world frame.
ModulePlacement inversePlacement(const ModulePlacement& p) {
    return {0, 0, (360 - p.rotation) % 360, p.cellSize};
}

} // namespace

Result<SurfacePoint> locateSurfacePoint(const LevelMesh& mesh, const Vec3& point,
                                        const Vec3& normal) {
    const double s = mesh.cellSize();
    const double tol = kSurfaceQueryTolerance * s;
    const Vec3 n = normalize(normal);
    if (length(normal) == 0 || !std::isfinite(length(normal)))
        return Error{"normal " + exactText(normal) + " has no direction"};

    // The cells whose box the point is in or next to (up to four on a corner).
    std::vector<int> candidates;
    for (double dx : {-tol, tol})
        for (double dz : {-tol, tol}) {
            const int c = mesh.grid().cellAt(static_cast<int>(std::floor((point.x + dx) / s)),
                                             static_cast<int>(std::floor((point.z + dz) / s)));
            if (c >= 0 && std::find(candidates.begin(), candidates.end(), c) == candidates.end())
                candidates.push_back(c);
        }
    std::sort(candidates.begin(), candidates.end());
    if (candidates.empty() || point.y < -tol || point.y > s + tol)
        return Error{"point " + exactText(point) + " is outside every cell"};

    const int res = mesh.resolution();
    const double h = s / res;
    double nearest = std::numeric_limits<double>::infinity();
    for (int c : candidates) {
        const ModulePlacement& placement = mesh.placement(c);
        const ModulePlacement inverse = inversePlacement(placement);
        const Vec3 corner{placement.cellX * s, 0, placement.cellZ * s};
        const Vec3 local = inverse.worldFromModulePoint(point - corner);
        const Vec3 localNormal = inverse.worldFromModuleDirection(n);
        // The cell's faces are consecutive blocks of (res+1)^2 vertices; a block's first
        // vertex carries the face's plane in the module frame (each face spans [0, s]^2).
        const int perFace = (res + 1) * (res + 1);
        const int faceCount = mesh.cellVertexCount(c) / perFace;
        for (int f = 0; f < faceCount; ++f) {
            const int base = mesh.cellFirstVertex(c) + f * perFace;
            AxisRect rect = mesh.localPatch(static_cast<std::size_t>(base));
            rect.lo[0] = rect.lo[1] = 0;
            rect.hi[0] = rect.hi[1] = s;
            if (dot(rect.normal(), localNormal) < 1 - 1e-6)
                continue;
            const double off = std::abs(local[rect.axis] - rect.plane);
            const double t0 = local[tangentAxis(rect.axis, 0)];
            const double t1 = local[tangentAxis(rect.axis, 1)];
            const double outside =
                std::max({rect.lo[0] - t0, t0 - rect.hi[0], rect.lo[1] - t1, t1 - rect.hi[1], 0.0});
            nearest = std::min(nearest, std::hypot(off, outside));
            if (off > tol || outside > tol)
                continue;
            // Bilinear weights over the face's (res+1)^2 grid: vertex (i, j) sits at
            // tangent coordinates (i*h, j*h), index firstVertex + j*(res+1) + i.
            const double u = std::clamp(t0 - rect.lo[0], 0.0, s) / h;
            const double v = std::clamp(t1 - rect.lo[1], 0.0, s) / h;
            const int i0 = std::min(static_cast<int>(std::floor(u)), res - 1);
            const int j0 = std::min(static_cast<int>(std::floor(v)), res - 1);
            const double fu = u - i0, fv = v - j0;
            SurfacePoint at;
            at.cell = c;
            at.face = f;
            at.vertices = {base + j0 * (res + 1) + i0, base + j0 * (res + 1) + i0 + 1,
                           base + (j0 + 1) * (res + 1) + i0, base + (j0 + 1) * (res + 1) + i0 + 1};
            at.weights = {(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv};
            return at;
        }
    }
    std::string message = "no surface facing " + exactText(n) + " at " + exactText(point);
    if (std::isfinite(nearest))
        message += " (the nearest surface facing that way is " + exactText(nearest) + " m away)";
    else
        message += " (no surface of the cells there faces that way)";
    return Error{message};
}

Vec3 interpolateAt(const SurfacePoint& at, const std::vector<Vec3>& values) {
    Vec3 out;
    for (int k = 0; k < 4; ++k) {
        MRT_CHECK(at.vertices[k] >= 0 && static_cast<std::size_t>(at.vertices[k]) < values.size(),
                  "vertex %d of %zu values", at.vertices[k], values.size());
        out += values[static_cast<std::size_t>(at.vertices[k])] * at.weights[k];
    }
    return out;
}

Result<Vec3> surfaceValue(const LevelMesh& mesh, const std::vector<Vec3>& values, const Vec3& point,
                          const Vec3& normal) {
    MRT_CHECK(values.size() == mesh.vertices().size(), "%zu values for %zu vertices", values.size(),
              mesh.vertices().size());
    Result<SurfacePoint> at = locateSurfacePoint(mesh, point, normal);
    if (!at)
        return Error{at.error()};
    return interpolateAt(*at, values);
}

Vec3 cellMean(const LevelMesh& mesh, const std::vector<Vec3>& values, int cell,
              std::optional<SurfaceGroup> group) {
    MRT_CHECK(cell >= 0 && cell < mesh.cellCount(), "cell %d of %d", cell, mesh.cellCount());
    MRT_CHECK(values.size() == mesh.vertices().size(), "%zu values for %zu vertices", values.size(),
              mesh.vertices().size());
    Vec3 sum;
    double area = 0;
    const int first = mesh.cellFirstVertex(cell);
    for (int i = first; i < first + mesh.cellVertexCount(cell); ++i) {
        const LevelVertex& v = mesh.vertices()[static_cast<std::size_t>(i)];
        if (group && v.group != *group)
            continue;
        sum += values[static_cast<std::size_t>(i)] * v.area;
        area += v.area;
    }
    return area > 0 ? sum / area : Vec3{};
}

} // namespace mrt
