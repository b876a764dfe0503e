#pragma once

#include "GpuTypes.h"

#include "mrt/level/Level.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace mrt::render {

/// Identifies a module face across level edits: a GI tile is reused while its cell keeps
/// its type and rotation.
struct FaceKey {
    int cellX = 0, cellZ = 0;
    std::uint8_t module = 0;
    std::uint16_t rotation = 0;
    std::uint8_t face = 0; ///< index into ModuleMesh::faces()
    bool operator==(const FaceKey& o) const {
        return cellX == o.cellX && cellZ == o.cellZ && module == o.module &&
               rotation == o.rotation && face == o.face;
    }
};

/// Hash of a FaceKey for unordered containers.
struct FaceKeyHash {
    std::size_t operator()(const FaceKey& k) const {
        std::uint64_t h = (std::uint64_t(std::uint32_t(k.cellX)) << 32) ^ std::uint32_t(k.cellZ);
        h = h * 0x9E3779B97F4A7C15ull ^ (k.module * 131u + k.rotation * 7u + k.face);
        return static_cast<std::size_t>(h ^ (h >> 29));
    }
};

/// One module face as the renderer draws it: a quad whose GI tile is a (N+1)^2 texel block.
struct RenderFace {
    FaceKey key;
    int cell = 0;             ///< index into Level::cells
    int tileX = 0, tileY = 0; ///< texel origin of the tile in the atlas
};

/// The level as the rasterizer sees it: two triangles per module face (not the dense GI grid:
/// lavapipe rasterizes on the CPU), each sampling its indirect light from a tile of the GI
/// atlas whose texel centres sit exactly on the GI vertices, so bilinear filtering is the
/// interpolation over the vertex grid.
class LevelGeometry {
public:
    LevelGeometry() = default;
    LevelGeometry(const Level& level, int resolution);

    int resolution() const { return m_resolution; }
    /// Texels per tile edge: resolution + 1.
    int tileSize() const { return m_resolution + 1; }
    int atlasWidth() const { return m_atlasWidth; }
    int atlasHeight() const { return m_atlasHeight; }
    const std::vector<FaceVertex>& vertices() const { return m_vertices; }
    const std::vector<std::uint32_t>& indices() const { return m_indices; }
    const std::vector<RenderFace>& faces() const { return m_faces; }
    /// Index range of cell c's faces: [cellFirstIndex(c), cellFirstIndex(c + 1)).
    std::uint32_t cellFirstIndex(int cell) const { return m_cellFirstIndex[cell]; }
    glm::vec3 boundsMin() const { return m_lo; }
    glm::vec3 boundsMax() const { return m_hi; }

private:
    int m_resolution = 8;
    int m_atlasWidth = 1, m_atlasHeight = 1;
    std::vector<FaceVertex> m_vertices;
    std::vector<std::uint32_t> m_indices;
    std::vector<RenderFace> m_faces;
    std::vector<std::uint32_t> m_cellFirstIndex{0};
    glm::vec3 m_lo{0}, m_hi{0};
};

/// Texels per tile edge plus one padding texel (a copy of the edge) between tiles.
inline constexpr int kTilePadding = 1;

} // namespace mrt::render
