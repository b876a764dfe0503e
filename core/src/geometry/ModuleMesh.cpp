#include "mrt/geometry/ModuleMesh.h"

#include "mrt/util/Check.h"

#include <algorithm>

namespace mrt {

ModuleMesh::ModuleMesh(ModuleType type, int resolution, double cellSize)
    : m_type(type), m_resolution(resolution), m_cellSize(cellSize) {
    MRT_CHECK(resolution >= 1 && resolution <= kMaxResolution, "resolution %d", resolution);
    MRT_CHECK(cellSize > 0, "cell size %g", cellSize);
    const double s = cellSize;
    addFace(SurfaceGroup::Floor, std::nullopt, 1, +1, 0.0);
    addFace(SurfaceGroup::Ceiling, std::nullopt, 1, -1, s);
    const SideSet open = openSidesAtRotation0(type);
    for (Side side : kAllSides) {
        if (open.has(side))
            continue;
        switch (side) {
        case Side::North: addFace(SurfaceGroup::Wall, side, 2, +1, 0.0); break;
        case Side::East: addFace(SurfaceGroup::Wall, side, 0, -1, s); break;
        case Side::South: addFace(SurfaceGroup::Wall, side, 2, -1, s); break;
        case Side::West: addFace(SurfaceGroup::Wall, side, 0, +1, 0.0); break;
        }
    }
}

void ModuleMesh::addFace(SurfaceGroup group, std::optional<Side> side, int axis, int sign,
                         double plane) {
    const int n = m_resolution;
    const double s = m_cellSize;
    const double h = s / n;
    ModuleFace face;
    face.group = group;
    face.side = side;
    face.rect.axis = axis;
    face.rect.sign = sign;
    face.rect.plane = plane;
    face.rect.lo[0] = face.rect.lo[1] = 0.0;
    face.rect.hi[0] = face.rect.hi[1] = s;
    face.firstVertex = static_cast<int>(m_vertices.size());
    const int faceIndex = static_cast<int>(m_faces.size());

    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            ModuleVertex v;
            const double a = i * h, b = j * h;
            v.position = face.rect.point(a, b);
            v.normal = face.rect.normal();
            v.group = group;
            v.face = faceIndex;
            v.patch = face.rect;
            v.patch.lo[0] = std::max(0.0, a - 0.5 * h);
            v.patch.hi[0] = std::min(s, a + 0.5 * h);
            v.patch.lo[1] = std::max(0.0, b - 0.5 * h);
            v.patch.hi[1] = std::min(s, b + 0.5 * h);
            v.area = v.patch.area();
            m_vertices.push_back(v);
        }
    }

    // Wind triangles counter-clockwise seen from the side the normal points to.
    const Vec3 t0 = face.rect.point(1, 0) - face.rect.point(0, 0);
    const Vec3 t1 = face.rect.point(0, 1) - face.rect.point(0, 0);
    const bool flip = dot(cross(t0, t1), face.rect.normal()) < 0;
    auto index = [&](int i, int j) {
        return static_cast<std::uint32_t>(face.firstVertex + j * (n + 1) + i);
    };
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            std::uint32_t a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1),
                          d = index(i, j + 1);
            if (flip) {
                m_triangles.push_back({a, c, b});
                m_triangles.push_back({a, d, c});
            } else {
                m_triangles.push_back({a, b, c});
                m_triangles.push_back({a, c, d});
            }
        }
    }
    m_faces.push_back(face);
}

namespace {

/// Rotate a horizontal offset (x, z) clockwise seen from above by a multiple of 90 degrees.
void rotateXZ(double& x, double& z, int rotation) {
    for (int r = 0; r < (rotation / 90) % 4; ++r) {
        double nx = -z, nz = x; // north (0,-1) -> east (1,0)
        x = nx;
        z = nz;
    }
}

} // namespace

Vec3 ModulePlacement::worldFromModulePoint(const Vec3& local) const {
    const double c = 0.5 * cellSize;
    double x = local.x - c, z = local.z - c;
    rotateXZ(x, z, rotation);
    return {x + c + cellX * cellSize, local.y, z + c + cellZ * cellSize};
}

Vec3 ModulePlacement::worldFromModuleDirection(const Vec3& local) const {
    double x = local.x, z = local.z;
    rotateXZ(x, z, rotation);
    return {x, local.y, z};
}

AxisRect ModulePlacement::worldFromModuleRect(const AxisRect& local) const {
    const Vec3 a = worldFromModulePoint(local.point(local.lo[0], local.lo[1]));
    const Vec3 b = worldFromModulePoint(local.point(local.hi[0], local.hi[1]));
    const Vec3 n = worldFromModuleDirection(local.normal());
    AxisRect out;
    out.axis = std::abs(n.x) > 0.5 ? 0 : (std::abs(n.y) > 0.5 ? 1 : 2);
    out.sign = n[out.axis] > 0 ? 1 : -1;
    out.plane = a[out.axis];
    for (int k = 0; k < 2; ++k) {
        const int t = tangentAxis(out.axis, k);
        out.lo[k] = std::min(a[t], b[t]);
        out.hi[k] = std::max(a[t], b[t]);
    }
    return out;
}

} // namespace mrt
