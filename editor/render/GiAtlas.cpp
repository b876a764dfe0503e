#include "GiAtlas.h"

#include "mrt/geometry/LevelMesh.h"

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#if defined(__F16C__)
#include <immintrin.h>
#endif

namespace mrt::render {

namespace {

/// One RGBA texel to half floats: one instruction where the CPU converts (F16C), which is
/// most of the atlas refill after every relight otherwise.
inline void packHalf4(const float* src, std::uint16_t* dst) {
#if defined(__F16C__)
    const __m128i h = _mm_cvtps_ph(_mm_loadu_ps(src), _MM_FROUND_TO_NEAREST_INT);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst), h);
#else
    for (int k = 0; k < 4; ++k)
        dst[k] = glm::packHalf1x16(src[k]);
#endif
}

/// Runs of vertices at the same lattice point with the same normal. Only vertices on a face's
/// edge (their patch is clipped, so smaller than h^2) can coincide with another face's: those
/// are sorted by position and grouped.
CoincidentGroups findCoincident(const LevelMesh& mesh) {
    const auto& verts = mesh.vertices();
    const double h = mesh.cellSize() / mesh.resolution();
    std::vector<std::pair<std::uint64_t, std::uint32_t>> edge;
    edge.reserve(verts.size() / 2);
    const auto q = [&](double x) { return std::uint64_t(std::llround(x / h) + 32768) & 0xFFFFF; };
    for (std::size_t i = 0; i < verts.size(); ++i) {
        const LevelVertex& v = verts[i];
        if (v.area > 0.99 * h * h)
            continue;
        const Vec3& n = v.normal;
        const int axis = std::abs(n.x) > 0.5 ? 0 : (std::abs(n.y) > 0.5 ? 1 : 2);
        const std::uint64_t normalCode = std::uint64_t(axis * 2 + (n[axis] > 0 ? 1 : 0));
        edge.push_back({(q(v.position.x) << 43) | (q(v.position.y) << 23) | (q(v.position.z) << 3) |
                            normalCode,
                        std::uint32_t(i)});
    }
    std::sort(edge.begin(), edge.end());
    CoincidentGroups groups;
    for (std::size_t a = 0; a < edge.size();) {
        std::size_t b = a + 1;
        while (b < edge.size() && edge[b].first == edge[a].first)
            ++b;
        if (b - a > 1) {
            for (std::size_t k = a; k < b; ++k)
                groups.vertices.push_back(edge[k].second);
            groups.ends.push_back(static_cast<std::uint32_t>(groups.vertices.size()));
        }
        a = b;
    }
    return groups;
}

/// The values with each coincident group replaced by its mean.
std::vector<Vec3> blendCoincident(const CoincidentGroups& groups, const std::vector<Vec3>& values) {
    std::vector<Vec3> out = values;
    std::uint32_t begin = 0;
    for (std::uint32_t end : groups.ends) {
        Vec3 sum;
        for (std::uint32_t k = begin; k < end; ++k)
            sum += values[groups.vertices[k]];
        sum = sum / double(end - begin);
        for (std::uint32_t k = begin; k < end; ++k)
            out[groups.vertices[k]] = sum;
        begin = end;
    }
    return out;
}

/// What the coincident groups depend on: the cells' placement, cell size and resolution.
std::vector<int> layoutKey(const Level& level, int resolution) {
    std::vector<int> key{resolution, static_cast<int>(level.cellSize * 1000)};
    for (const Cell& c : level.cells)
        key.insert(key.end(), {c.x, c.z, int(c.module), c.rotation});
    return key;
}

} // namespace

void GiAtlas::update(const LitLevel& lit) {
    m_maxError = 0;
    if (!lit.level || !lit.lighting || !lit.lighting->mesh) {
        m_tiles.clear();
        return;
    }
    const LevelMesh& mesh = *lit.lighting->mesh;
    m_resolution = mesh.resolution();
    // The groups depend on the layout only: a light drag reuses them.
    std::vector<int> layout = layoutKey(*lit.level, m_resolution);
    if (layout != m_groupsKey) {
        m_groups = findCoincident(mesh);
        m_groupsKey = std::move(layout);
        m_tiles.clear(); // same layout: tiles are overwritten in place
    }
    const std::vector<Vec3> indirect = blendCoincident(m_groups, lit.lighting->indirect);
    std::vector<Vec3> reference;
    const bool hasReference =
        lit.reference && lit.reference->mesh && lit.reference->indirect.size() == indirect.size();
    if (hasReference)
        reference = blendCoincident(m_groups, lit.reference->indirect);
    const int t = m_resolution + 1;
    for (int c = 0; c < mesh.cellCount(); ++c) {
        const Cell& cell = lit.level->cells[c];
        const ModuleMesh& module = mesh.moduleMesh(cell.module);
        const int first = mesh.cellFirstVertex(c);
        for (int f = 0; f < static_cast<int>(module.faces().size()); ++f) {
            const FaceKey key{cell.x, cell.z, static_cast<std::uint8_t>(cell.module),
                              static_cast<std::uint16_t>(cell.rotation),
                              static_cast<std::uint8_t>(f)};
            std::vector<float>& tile = m_tiles[key];
            tile.assign(std::size_t(t) * t * 4, 0.0f);
            const int fv = first + module.faces()[f].firstVertex;
            for (int j = 0; j < t; ++j)
                for (int i = 0; i < t; ++i) {
                    const int v = fv + j * t + i;
                    float* px = &tile[(std::size_t(j) * t + i) * 4];
                    px[0] = float(indirect[v].x);
                    px[1] = float(indirect[v].y);
                    px[2] = float(indirect[v].z);
                    if (hasReference) {
                        const Vec3 d = indirect[v] - reference[v];
                        const double e = (std::abs(d.x) + std::abs(d.y) + std::abs(d.z)) / 3.0;
                        px[3] = float(e);
                        m_maxError = std::max(m_maxError, e);
                    }
                }
        }
    }
}

std::vector<std::uint16_t> GiAtlas::texels(const LevelGeometry& geometry) const {
    const int w = geometry.atlasWidth(), h = geometry.atlasHeight();
    std::vector<std::uint16_t> out(std::size_t(w) * h * 4, 0);
    const int t = geometry.tileSize();
    if (m_resolution + 1 != t)
        return out; // lit at another resolution: nothing matches
    for (const RenderFace& face : geometry.faces()) {
        auto it = m_tiles.find(face.key);
        if (it == m_tiles.end())
            continue;
        const std::vector<float>& tile = it->second;
        // The tile plus a padding row and column that repeat its last texels.
        for (int j = 0; j < t + kTilePadding; ++j)
            for (int i = 0; i < t + kTilePadding; ++i) {
                const int si = std::min(i, t - 1), sj = std::min(j, t - 1);
                const float* src = &tile[(std::size_t(sj) * t + si) * 4];
                packHalf4(src, &out[(std::size_t(face.tileY + j) * w + face.tileX + i) * 4]);
            }
    }
    return out;
}

} // namespace mrt::render
