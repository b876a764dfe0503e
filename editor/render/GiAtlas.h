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
    /// RGBA half-float texels of the atlas for `geometry`: rgb indirect irradiance (W/m^2),
    /// a |indirect - reference| (mean over RGB). Faces with no tile are zero.
    std::vector<std::uint16_t> texels(const LevelGeometry& geometry) const;

private:
    int m_resolution = 0;
    double m_maxError = 0;
    std::unordered_map<FaceKey, std::vector<float>, FaceKeyHash> m_tiles; ///< 4 floats / texel
    CoincidentGroups m_groups;
    std::vector<int> m_groupsKey;
};

} // namespace mrt::render
