#include "mrt/transport/RadianceGather.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/runtime/SurfaceQuery.h"
#include "mrt/transport/RayScene.h"
#include "mrt/util/Check.h"

#include <cmath>
#include <numbers>

namespace mrt {

Vec3 gatherIrradiance(const LevelMesh& mesh, const RayScene& scene,
                      const std::vector<Vec3>& radiosity, const Vec3& point, const Vec3& normal,
                      int samplesPerAxis) {
    MRT_CHECK(radiosity.size() == mesh.vertices().size() && samplesPerAxis >= 1,
              "%zu radiosities for %zu vertices, %d samples", radiosity.size(),
              mesh.vertices().size(), samplesPerAxis);
    constexpr double kPi = std::numbers::pi;
    // An orthonormal frame around the normal.
    const Vec3 n = normalize(normal);
    const Vec3 helper = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 t = normalize(cross(helper, n)), b = cross(n, t);
    const int m = samplesPerAxis;
    Vec3 sum;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            // Cosine-weighted direction: concentric map of the cell centre onto the disk,
            // lifted to the hemisphere.
            const double sa = 2 * (i + 0.5) / m - 1, sb = 2 * (j + 0.5) / m - 1;
            double r, phi;
            if (std::abs(sa) > std::abs(sb)) {
                r = sa;
                phi = kPi / 4 * (sb / sa);
            } else {
                r = sb;
                phi = kPi / 2 - kPi / 4 * (sa / sb);
            }
            const double dx = r * std::cos(phi), dy = r * std::sin(phi);
            const double dz = std::sqrt(std::max(0.0, 1 - dx * dx - dy * dy));
            const Vec3 d = t * dx + b * dy + n * dz;
            ShadowRay ray{{static_cast<float>(point.x), static_cast<float>(point.y),
                           static_cast<float>(point.z)},
                          {static_cast<float>(d.x), static_cast<float>(d.y),
                           static_cast<float>(d.z)},
                          1e7f};
            const auto hit = scene.intersect(ray);
            if (!hit)
                continue;
            const auto& tri = mesh.triangles()[hit->triangle];
            const Vec3 facing = mesh.vertices()[tri[0]].normal;
            if (dot(facing, d) < 0) {
                sum += radiosity[tri[0]] * (1.0 - hit->u - hit->v) + radiosity[tri[1]] * hit->u +
                       radiosity[tri[2]] * hit->v;
                continue;
            }
            // The back of a wall: back-to-back walls of neighbouring cells share a plane, and
            // the ray may report either. Read the wall facing the ray there, if there is one;
            // a lone wall's back faces no cell and is black.
            const Vec3 at = point + d * hit->distance;
            if (const auto front = locateSurfacePoint(mesh, at, -facing))
                sum += interpolateAt(*front, radiosity);
        }
    // E = integral of L cos = pi * mean of L over cosine-distributed directions, L = b / pi.
    return sum / (static_cast<double>(m) * m);
}

} // namespace mrt
