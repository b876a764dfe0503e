#pragma once

#include "mrt/util/Vec3.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

// Embree stays behind one source file (core/src/transport/EmbreeRayScene.cpp).
struct RTCDeviceTy;
struct RTCSceneTy;

namespace mrt {

class LevelMesh;

/// A visibility query: is anything between origin and origin + direction * length?
struct ShadowRay {
    float origin[3];
    float direction[3]; ///< unit
    float length;       ///< metres; the ray ignores hits beyond it
};

/// Ray-traceable triangles of a level (Embree BVH). Both faces of a triangle block light:
/// a wall is opaque from behind as well.
class RayScene {
public:
    explicit RayScene(const LevelMesh& mesh);
    ~RayScene();
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    /// True when the segment from a to b hits a triangle, ignoring the last `endGap` metres
    /// before b (so a segment may end on a surface). Thread-safe.
    bool occluded(const Vec3& a, const Vec3& b, double endGap) const;
    /// Batch query: hit[i] = 1 when rays[i] is blocked. Thread-safe.
    void occluded(const ShadowRay* rays, std::size_t count, std::uint8_t* hit) const;

    /// Nearest triangle along a ray within `ray.length`: its index into LevelMesh::triangles(),
    /// distance and barycentric (u, v) of the hit. Thread-safe.
    struct Hit {
        std::uint32_t triangle = 0;
        float distance = 0;
        float u = 0, v = 0;
    };
    std::optional<Hit> intersect(const ShadowRay& ray) const;

private:
    RTCDeviceTy* m_device = nullptr;
    RTCSceneTy* m_scene = nullptr;
};

/// Offset that moves ray end points off their surface, relative to the cell size.
/// Large against float round-off at 256 m (3e-5 m), small against the 0.5 m vertex spacing.
inline constexpr double kRayOffsetRelative = 1e-4;

} // namespace mrt
