#pragma once

#include "GpuTypes.h"
#include "RenderScene.h"

#include "mrt/level/Level.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace mrt::render {

/// Radius of a probe's sphere in the probes view, metres.
inline constexpr float kProbeSphereRadius = 0.12f;
/// Albedo of a dynamic object without an "albedo" in its extra keys.
inline constexpr float kDefaultObjectAlbedo = 0.7f;

/// The sphere instances of one frame: first the level's dynamic objects, each with the probe
/// SH blended at its centre (LightProbes::shAt; zero without probes) and direct light, then
/// in the probes view one small white sphere per probe lit by its own SH only.
struct ObjectInstances {
    std::vector<GpuObject> instances;
    int objectCount = 0; ///< instances [0, objectCount) are objects, the rest probes
};

/// Build the instances of `scene` now: the objects where the level has them this frame (so a
/// moved object is relit at once from the newest probes), `cellMasks` from LightCulling.
ObjectInstances buildObjectInstances(const RenderScene& scene,
                                     const std::vector<std::uint32_t>& cellMasks);

/// Albedo of a dynamic object: Object::extra "albedo" [r, g, b] (each clamped to 0..1), else
/// kDefaultObjectAlbedo grey.
glm::vec3 objectAlbedo(const Object& object);

/// The lights a sphere may see, as a LightCulling mask: bit i when light i reaches any cell the
/// sphere's footprint overlaps, bit 16 + i when the sphere lies wholly in light i's own cell
/// (no shadow lookup). Outside every cell: all `lightCount` lights, with shadow lookups.
std::uint32_t sphereLightMask(const Level& level, const std::vector<std::uint32_t>& cellMasks,
                              const Vec3& centre, double radius, int lightCount);

} // namespace mrt::render
