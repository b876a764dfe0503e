#include "LevelGeometry.h"

#include "mrt/geometry/ModuleMesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

namespace mrt::render {

LevelGeometry::LevelGeometry(const Level& level, int resolution) : m_resolution(resolution) {
    std::array<std::unique_ptr<ModuleMesh>, kModuleTypeCount> meshes;
    int faceCount = 0;
    for (const Cell& c : level.cells) {
        auto& mesh = meshes[static_cast<int>(c.module)];
        if (!mesh)
            mesh = std::make_unique<ModuleMesh>(c.module, resolution, level.cellSize);
        faceCount += static_cast<int>(mesh->faces().size());
    }
    // Lay tiles out in rows, about square.
    const int stride = tileSize() + kTilePadding;
    const int perRow =
        std::max(1, static_cast<int>(std::ceil(std::sqrt(double(std::max(faceCount, 1))))));
    const int rows = (faceCount + perRow - 1) / perRow;
    m_atlasWidth = perRow * stride;
    m_atlasHeight = std::max(1, rows) * stride;

    const double s = level.cellSize;
    const int n = resolution;
    m_lo = glm::vec3(1e30f);
    m_hi = glm::vec3(-1e30f);
    for (int ci = 0; ci < static_cast<int>(level.cells.size()); ++ci) {
        const Cell& c = level.cells[ci];
        const ModuleMesh& mesh = *meshes[static_cast<int>(c.module)];
        ModulePlacement placement;
        placement.cellX = c.x;
        placement.cellZ = c.z;
        placement.rotation = c.rotation;
        placement.cellSize = s;
        m_lo = glm::min(m_lo, glm::vec3(c.x * s, 0, c.z * s));
        m_hi = glm::max(m_hi, glm::vec3((c.x + 1) * s, s, (c.z + 1) * s));
        for (int f = 0; f < static_cast<int>(mesh.faces().size()); ++f) {
            const ModuleFace& face = mesh.faces()[f];
            const int index = static_cast<int>(m_faces.size());
            RenderFace rf;
            rf.key = {c.x, c.z, static_cast<std::uint8_t>(c.module),
                      static_cast<std::uint16_t>(c.rotation), static_cast<std::uint8_t>(f)};
            rf.cell = ci;
            rf.tileX = (index % perRow) * stride;
            rf.tileY = (index / perRow) * stride;
            m_faces.push_back(rf);

            const Vec3 albedo = level.albedo(ci, face.group);
            const Vec3 normal = placement.worldFromModuleDirection(face.rect.normal());
            // Corner (a, b) of the face in its tangent coordinates; texel (a*n, b*n) of the
            // tile is the GI vertex there (ModuleMesh numbers vertices j*(n+1)+i).
            const std::uint32_t base = static_cast<std::uint32_t>(m_vertices.size());
            const int corners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            for (const auto& k : corners) {
                const Vec3 local = face.rect.point(k[0] * s, k[1] * s);
                const Vec3 p = placement.worldFromModulePoint(local);
                FaceVertex v{};
                v.position[0] = float(p.x), v.position[1] = float(p.y), v.position[2] = float(p.z);
                v.normal[0] = float(normal.x), v.normal[1] = float(normal.y),
                v.normal[2] = float(normal.z);
                v.albedo[0] = float(albedo.x), v.albedo[1] = float(albedo.y),
                v.albedo[2] = float(albedo.z);
                v.atlasUv[0] = float((rf.tileX + 0.5 + k[0] * n) / m_atlasWidth);
                v.atlasUv[1] = float((rf.tileY + 0.5 + k[1] * n) / m_atlasHeight);
                v.faceUv[0] = float(k[0]);
                v.faceUv[1] = float(k[1]);
                v.cell = ci;
                m_vertices.push_back(v);
            }
            // Wind counter-clockwise seen from the side the normal points to (into the cell).
            const Vec3 t0 = face.rect.point(1, 0) - face.rect.point(0, 0);
            const Vec3 t1 = face.rect.point(0, 1) - face.rect.point(0, 0);
            const bool flip = dot(cross(t0, t1), face.rect.normal()) < 0;
            const std::uint32_t quad[6] = {0, 1, 2, 0, 2, 3}, quadFlipped[6] = {0, 2, 1, 0, 3, 2};
            for (std::uint32_t q : (flip ? quadFlipped : quad))
                m_indices.push_back(base + q);
        }
        m_cellFirstIndex.push_back(static_cast<std::uint32_t>(m_indices.size()));
    }
    if (level.cells.empty())
        m_lo = m_hi = glm::vec3(0);
}

} // namespace mrt::render
