#include "ObjectInstances.h"

#include "mrt/runtime/LightProbes.h"

#include <algorithm>
#include <cmath>

namespace mrt::render {

namespace {

void setSh(GpuObject& o, const Sh9Rgb& sh) {
    for (int i = 0; i < kShCount; ++i)
        o.sh[i] = glm::vec4(float(sh[i].x), float(sh[i].y), float(sh[i].z), 0.0f);
}

} // namespace

glm::vec3 objectAlbedo(const Object& object) {
    const Json& a = object.extra.contains("albedo") ? object.extra["albedo"] : Json();
    if (!a.is_array() || a.size() != 3 ||
        !std::all_of(a.begin(), a.end(), [](const Json& v) { return v.is_number(); }))
        return glm::vec3(kDefaultObjectAlbedo);
    glm::vec3 out;
    for (int c = 0; c < 3; ++c)
        out[c] = std::clamp(a[c].get<float>(), 0.0f, 1.0f);
    return out;
}

std::uint32_t sphereLightMask(const Level& level, const std::vector<std::uint32_t>& cellMasks,
                              const Vec3& centre, double radius, int lightCount) {
    const std::uint32_t all = lightCount >= 16 ? 0xFFFFu : (1u << lightCount) - 1u;
    const double s = level.cellSize;
    // A footprint far out or huge (a typo in a level file) sees every light, shadowed.
    const double extent = std::max(std::abs(centre.x), std::abs(centre.z)) + radius;
    if (!(extent < 1e6 * s) || !(radius < 16 * s))
        return all;
    const int x0 = int(std::floor((centre.x - radius) / s)),
              x1 = int(std::floor((centre.x + radius) / s));
    const int z0 = int(std::floor((centre.z - radius) / s)),
              z1 = int(std::floor((centre.z + radius) / s));
    std::uint32_t reach = 0, home = 0xFFFF0000u;
    bool any = false;
    for (int z = z0; z <= z1; ++z)
        for (int x = x0; x <= x1; ++x) {
            const int c = level.findCell(x, z);
            if (c < 0 || c >= static_cast<int>(cellMasks.size())) {
                home = 0; // part of the sphere is outside its cells: shadows may apply
                continue;
            }
            any = true;
            reach |= cellMasks[c] & 0xFFFFu;
            home &= cellMasks[c] & 0xFFFF0000u;
        }
    if (!any)
        return all;
    return reach | home;
}

ObjectInstances buildObjectInstances(const RenderScene& scene,
                                     const std::vector<std::uint32_t>& cellMasks) {
    ObjectInstances out;
    const Level& level = *scene.level;
    const LightProbes* probes = scene.lit.lighting ? scene.lit.lighting->probes.get() : nullptr;
    const int lightCount = std::min<int>(static_cast<int>(level.lights.size()), kMaxLights);
    for (int i = 0; i < static_cast<int>(level.objects.size()); ++i) {
        const Object& object = level.objects[i];
        GpuObject g{};
        g.centreRadius = glm::vec4(float(object.position.x), float(object.position.y),
                                   float(object.position.z), float(object.radius));
        g.albedo = glm::vec4(objectAlbedo(object), 1.0f);
        g.flags = glm::uvec4(
            sphereLightMask(level, cellMasks, object.position, object.radius, lightCount), 1u,
            i == scene.selectedObject ? 1u : 0u, 0u);
        // The probes of the newest relight, looked up where the object is now: moving it
        // needs no relight to change its indirect light.
        if (probes)
            if (const std::optional<Sh9Rgb> sh = probes->shAt(object.position))
                setSh(g, *sh);
        out.instances.push_back(g);
    }
    out.objectCount = static_cast<int>(out.instances.size());
    if (scene.view == ViewMode::Probes && probes) {
        const std::vector<float>& data = probes->shData();
        for (int p = 0; p < probes->probeCount(); ++p) {
            GpuObject g{};
            const Vec3 c = probes->probePosition(p);
            g.centreRadius = glm::vec4(float(c.x), float(c.y), float(c.z), kProbeSphereRadius);
            // White: the sphere shows E / pi, the probe's own irradiance, unscaled.
            g.albedo = glm::vec4(1.0f);
            const float* sh = data.data() + static_cast<std::size_t>(p) * kShCount * 3;
            for (int k = 0; k < kShCount; ++k)
                g.sh[k] = glm::vec4(sh[k * 3], sh[k * 3 + 1], sh[k * 3 + 2], 0.0f);
            out.instances.push_back(g);
        }
    }
    return out;
}

} // namespace mrt::render
