#include "mrt/transport/DirectLight.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/transport/RayScene.h"
#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace mrt {

double minLightDistance(double cellSize, int resolution) {
    return cellSize / resolution / std::sqrt(std::numbers::pi);
}

double spotFactor(const Light& light, const Vec3& toPoint) {
    if (light.type != LightType::Spot)
        return 1.0;
    const double len = length(toPoint);
    if (len <= 0)
        return 1.0;
    const double cosAngle = dot(toPoint, light.direction) / len;
    const double deg = std::numbers::pi / 180.0;
    const double cosInner = std::cos(light.innerAngle * deg);
    const double cosOuter = std::cos(light.outerAngle * deg);
    if (cosAngle >= cosInner)
        return 1.0;
    if (cosAngle <= cosOuter)
        return 0.0;
    const double t = (cosAngle - cosOuter) / (cosInner - cosOuter);
    return t * t * (3.0 - 2.0 * t);
}

Vec3 unshadowedIrradiance(const Light& light, const Vec3& p, const Vec3& n, double minDistance) {
    const Vec3 toLight = light.position - p;
    const double r2 = dot(toLight, toLight);
    const double r = std::sqrt(r2);
    if (r <= 0)
        return {};
    const double cosTheta = dot(n, toLight) / r;
    if (cosTheta <= 0)
        return {};
    const double factor = spotFactor(light, -toLight);
    if (factor <= 0)
        return {};
    return light.intensity * (factor * cosTheta / std::max(r2, minDistance * minDistance));
}

namespace {

/// The shadow-ray origin of a vertex: just off the surface and a little towards the patch
/// centre, so a vertex on a crease does not start inside the neighbouring face (or the
/// coincident wall of the next cell).
Vec3 shadowOrigin(const LevelMesh& mesh, std::size_t i, double eps) {
    const LevelVertex& v = mesh.vertices()[i];
    return v.position + v.normal * eps + (mesh.patch(i).center() - v.position) * 0.01;
}

/// One light at vertex i, with its shadow ray.
Vec3 shadowedIrradiance(const Light& light, const LevelMesh& mesh, std::size_t i,
                        const RayScene& scene, double rMin, double eps) {
    const LevelVertex& v = mesh.vertices()[i];
    const Vec3 e = unshadowedIrradiance(light, v.position, v.normal, rMin);
    if (e == Vec3{} || scene.occluded(shadowOrigin(mesh, i, eps), light.position, eps))
        return {};
    return e;
}

} // namespace

std::vector<Vec3> computeDirectIrradiance(const LevelMesh& mesh, const RayScene& scene,
                                          const std::vector<Light>& lights) {
    const auto& verts = mesh.vertices();
    std::vector<Vec3> direct(verts.size());
    const double rMin = minLightDistance(mesh.cellSize(), mesh.resolution());
    const double eps = kRayOffsetRelative * mesh.cellSize();
    parallelFor(verts.size(), 512, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            Vec3 sum;
            for (const Light& light : lights)
                sum += shadowedIrradiance(light, mesh, i, scene, rMin, eps);
            direct[i] = sum;
        }
    });
    return direct;
}

LightContribution computeLightContribution(const LevelMesh& mesh, const RayScene& scene,
                                           const Light& light, const std::vector<int>& cells) {
    return updateLightContribution(mesh, scene, light, cells, {}, {});
}

LightContribution updateLightContribution(const LevelMesh& mesh, const RayScene& scene,
                                          const Light& light, const std::vector<int>& cells,
                                          const LightContribution& previous,
                                          const std::vector<int>& previousOf,
                                          int* computedCells) {
    MRT_CHECK(previousOf.empty() || previousOf.size() == cells.size(),
              "%zu previous cells for %zu cells", previousOf.size(), cells.size());
    // Where each previous cell's values start.
    std::unordered_map<int, std::size_t> previousStart;
    if (!previousOf.empty())
        for (std::size_t c = 0; c < previous.cells.size(); ++c)
            previousStart.emplace(previous.cells[c], previous.starts[c]);
    LightContribution out;
    out.cells = cells;
    std::vector<std::size_t>& offset = out.starts;
    offset.assign(cells.size() + 1, 0);
    std::vector<std::ptrdiff_t> source(cells.size(), -1); // previous values to copy, or -1
    int computed = 0;
    for (std::size_t c = 0; c < cells.size(); ++c) {
        offset[c + 1] = offset[c] + static_cast<std::size_t>(mesh.cellVertexCount(cells[c]));
        if (!previousOf.empty() && previousOf[c] >= 0)
            if (auto it = previousStart.find(previousOf[c]); it != previousStart.end())
                source[c] = static_cast<std::ptrdiff_t>(it->second);
        computed += source[c] < 0 ? 1 : 0;
    }
    out.values.resize(offset.back());
    const double rMin = minLightDistance(mesh.cellSize(), mesh.resolution());
    const double eps = kRayOffsetRelative * mesh.cellSize();
    parallelFor(cells.size(), 1, [&](std::size_t begin, std::size_t end) {
        for (std::size_t c = begin; c < end; ++c) {
            const int n = mesh.cellVertexCount(cells[c]);
            if (source[c] >= 0) {
                std::copy_n(previous.values.begin() + source[c], n,
                            out.values.begin() + static_cast<std::ptrdiff_t>(offset[c]));
                continue;
            }
            const int first = mesh.cellFirstVertex(cells[c]);
            for (int i = 0; i < n; ++i)
                out.values[offset[c] + i] =
                    shadowedIrradiance(light, mesh, static_cast<std::size_t>(first + i), scene,
                                       rMin, eps);
        }
    });
    if (computedCells)
        *computedCells = computed;
    return out;
}

} // namespace mrt
