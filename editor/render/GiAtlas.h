#pragma once

#include "LevelGeometry.h"
#include "LitLevel.h"

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace mrt::render {

/// Vertices of a level mesh that coincide (same point, same normal), as runs.
struct CoincidentGroups {
    std::vector<std::uint32_t> vertices; ///< grouped vertex indices
    std::vector<std::uint32_t> ends;     ///< end of each group in `vertices`
};

/// The indirect light of a relight, kept per module face as a (N+1)^2 block of GI vertex
/// values, so it can be laid into the atlas of whatever geometry is drawn now (cells edited
/// since keep their tile until the next relight covers them).
class GiAtlas {
public:
    /// Take the vertex lighting of `lit`. Vertices that coincide in space with the same normal
    /// (the shared edge of two coplanar faces of neighbouring modules) are averaged, so the
    /// interpolated light is continuous across module boundaries.
    void update(const LitLevel& lit);
    bool empty() const { return m_tiles.empty(); }
    int resolution() const { return m_resolution; }
    /// Largest |indirect - reference| over all vertices, W/m^2 (0 without a reference).
    double maxError() const { return m_maxError; }
    /// RGBA half-float texels of the atlas for `geometry` into `out` (atlasWidth x atlasHeight
    /// x 4 halves, e.g. a mapped staging buffer): rgb indirect irradiance (W/m^2), a
    /// |indirect - reference| (mean over RGB). Faces with no tile are zero.
    void writeTexels(const LevelGeometry& geometry, std::uint16_t* out) const;

private:
    /// Texels of one padded tile: (N + 1 + kTilePadding)^2 x RGBA.
    std::size_t tileHalves() const;

    int m_resolution = 0;
    double m_maxError = 0;
    // Per layout (rebuilt when cells, cell size or resolution change; a light drag keeps it):
    std::unordered_map<FaceKey, std::uint32_t, FaceKeyHash> m_slots; ///< face -> tile index
    std::vector<std::uint32_t> m_slotFirstVertex; ///< tile index -> first mesh vertex
    std::vector<std::int32_t> m_groupOf;          ///< vertex -> coincident group, or -1
    CoincidentGroups m_groups;
    std::vector<int> m_groupsKey;
    // Per relight: every tile, padded and packed as the atlas holds it.
    std::vector<std::uint16_t> m_tiles;
};

} // namespace mrt::render
