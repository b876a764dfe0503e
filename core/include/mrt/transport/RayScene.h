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
/// a wall is opaque from behind as well. Each cell is its own Embree geometry in a two-level
/// (dynamic) scene, so a layout edit rebuilds the BVHs of the cells it changed and the small
/// tree above them, not the whole level.
class RayScene {
public:
    explicit RayScene(const LevelMesh& mesh);
    /// Follow `mesh` after LevelMesh::update: `kept[c]` is the index cell c had in the mesh
    /// this scene followed before, where its triangles are unchanged, else -1 (what update
    /// returned). Not thread-safe against queries.
    void update(const LevelMesh& mesh, const std::vector<int>& kept);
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
    /// Attach cell c of `mesh` as a new geometry; returns its geometry ID.
    unsigned attachCell(const LevelMesh& mesh, int c);

    RTCDeviceTy* m_device = nullptr;
    RTCSceneTy* m_scene = nullptr;
    std::vector<unsigned> m_geometryOfCell;
    std::vector<int> m_cellOfGeometry;       ///< by geometry ID; -1 for detached IDs
    std::vector<std::uint32_t> m_firstTriangle; ///< by cell: LevelMesh::cellFirstTriangle
};

/// Offset that moves ray end points off their surface, relative to the cell size.
/// Large against float round-off at 256 m (3e-5 m), small against the 0.5 m vertex spacing.
inline constexpr double kRayOffsetRelative = 1e-4;

} // namespace mrt
