#include "GiAtlas.h"

#include "mrt/geometry/LevelMesh.h"

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#if defined(__F16C__)
#include <immintrin.h>
#endif

namespace mrt::render {

namespace {

/// One RGBA texel to half floats: rgb from `e`, alpha `a`. With F16C one conversion
/// instruction, the four floats built in a register (assembling them in memory and loading
/// them back stalled on store forwarding, most of the atlas refill).
inline void packHalf4(const Vec3& e, float a, std::uint16_t* dst) {
#if defined(__F16C__)
    const __m128 v = _mm_set_ps(a, float(e.z), float(e.y), float(e.x));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst), _mm_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT));
#else
    const float src[4] = {float(e.x), float(e.y), float(e.z), a};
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

/// Each coincident group's mean of `values`.
std::vector<Vec3> groupMeans(const CoincidentGroups& groups, const std::vector<Vec3>& values) {
    std::vector<Vec3> means;
    means.reserve(groups.ends.size());
    std::uint32_t begin = 0;
    for (std::uint32_t end : groups.ends) {
        Vec3 sum;
        for (std::uint32_t k = begin; k < end; ++k)
            sum += values[groups.vertices[k]];
        means.push_back(sum / double(end - begin));
        begin = end;
    }
    return means;
}

/// What the coincident groups depend on: the cells' placement, cell size and resolution.
std::vector<int> layoutKey(const Level& level, int resolution) {
    std::vector<int> key{resolution, static_cast<int>(level.cellSize * 1000)};
    for (const Cell& c : level.cells)
        key.insert(key.end(), {c.x, c.z, int(c.module), c.rotation});
    return key;
}

} // namespace

std::size_t GiAtlas::tileHalves() const {
    const std::size_t side = std::size_t(m_resolution + 1 + kTilePadding);
    return side * side * 4;
}

void GiAtlas::update(const LitLevel& lit) {
    m_maxError = 0;
    if (!lit.level || !lit.lighting || !lit.lighting->mesh) {
        m_slots.clear();
        m_tiles.clear();
        m_groupsKey.clear();
        return;
    }
    const LevelMesh& mesh = *lit.lighting->mesh;
    // The groups and tile slots depend on the layout only: a light drag reuses them.
    std::vector<int> layout = layoutKey(*lit.level, mesh.resolution());
    if (layout != m_groupsKey) {
        m_resolution = mesh.resolution();
        m_groups = findCoincident(mesh);
        m_groupOf.assign(mesh.vertices().size(), -1);
        for (std::uint32_t g = 0, begin = 0; g < m_groups.ends.size(); begin = m_groups.ends[g++])
            for (std::uint32_t k = begin; k < m_groups.ends[g]; ++k)
                m_groupOf[m_groups.vertices[k]] = std::int32_t(g);
        m_slots.clear();
        m_slotFirstVertex.clear();
        for (int c = 0; c < mesh.cellCount(); ++c) {
            const Cell& cell = lit.level->cells[c];
            const ModuleMesh& module = mesh.moduleMesh(cell.module);
            for (int f = 0; f < static_cast<int>(module.faces().size()); ++f) {
                const FaceKey key{cell.x, cell.z, static_cast<std::uint8_t>(cell.module),
                                  static_cast<std::uint16_t>(cell.rotation),
                                  static_cast<std::uint8_t>(f)};
                m_slots[key] = static_cast<std::uint32_t>(m_slotFirstVertex.size());
                m_slotFirstVertex.push_back(
                    std::uint32_t(mesh.cellFirstVertex(c) + module.faces()[f].firstVertex));
            }
        }
        m_tiles.assign(m_slotFirstVertex.size() * tileHalves(), 0);
        m_groupsKey = std::move(layout);
    }
    const std::vector<Vec3>& indirect = lit.lighting->indirect;
    const std::vector<Vec3> means = groupMeans(m_groups, indirect);
    const bool hasReference =
        lit.reference && lit.reference->mesh && lit.reference->indirect.size() == indirect.size();
    std::vector<Vec3> referenceMeans;
    if (hasReference)
        referenceMeans = groupMeans(m_groups, lit.reference->indirect);
    // Each tile packed once here, its padding row and column repeating its last texels, so
    // writeTexels() is row copies.
    const int t = m_resolution + 1, side = t + kTilePadding;
    const std::size_t halves = tileHalves();
    for (std::size_t slot = 0; slot < m_slotFirstVertex.size(); ++slot) {
        std::uint16_t* tile = &m_tiles[slot * halves];
        const std::uint32_t fv = m_slotFirstVertex[slot];
        for (int j = 0; j < side; ++j)
            for (int i = 0; i < side; ++i) {
                const std::uint32_t v =
                    fv + std::uint32_t(std::min(j, t - 1) * t + std::min(i, t - 1));
                const std::int32_t g = m_groupOf[v];
                const Vec3& e = g >= 0 ? means[std::size_t(g)] : indirect[v];
                float error = 0.0f;
                if (hasReference) {
                    const Vec3 d =
                        e - (g >= 0 ? referenceMeans[std::size_t(g)] : lit.reference->indirect[v]);
                    const double err = (std::abs(d.x) + std::abs(d.y) + std::abs(d.z)) / 3.0;
                    error = float(err);
                    m_maxError = std::max(m_maxError, err);
                }
                packHalf4(e, error, tile + (std::size_t(j) * side + i) * 4);
            }
    }
}

void GiAtlas::writeTexels(const LevelGeometry& geometry, std::uint16_t* out) const {
    const int w = geometry.atlasWidth(), h = geometry.atlasHeight();
    std::memset(out, 0, std::size_t(w) * h * 4 * sizeof(std::uint16_t));
    const int side = geometry.tileSize() + kTilePadding;
    if (m_tiles.empty() || m_resolution + 1 != geometry.tileSize())
        return; // lit at another resolution: nothing matches
    const std::size_t halves = tileHalves(), row = std::size_t(side) * 4;
    for (const RenderFace& face : geometry.faces()) {
        auto it = m_slots.find(face.key);
        if (it == m_slots.end())
            continue; // a face edited in since the relight: no light yet
        const std::uint16_t* tile = &m_tiles[it->second * halves];
        for (int j = 0; j < side; ++j)
            std::memcpy(&out[(std::size_t(face.tileY + j) * w + face.tileX) * 4], tile + j * row,
                        row * sizeof(std::uint16_t));
    }
}

} // namespace mrt::render
