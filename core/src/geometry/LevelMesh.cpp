#include "mrt/geometry/LevelMesh.h"

#include "mrt/util/Check.h"


namespace mrt {

LevelMesh::LevelMesh(const Level& level, int resolution)
    : m_resolution(resolution), m_cellSize(level.cellSize), m_grid(level) {
    for (ModuleType t : kAllModuleTypes)
        m_modules[static_cast<int>(t)] =
            std::make_unique<ModuleMesh>(t, resolution, level.cellSize);

    m_cellFirst.reserve(level.cells.size() + 1);
    for (int c = 0; c < static_cast<int>(level.cells.size()); ++c) {
        const Cell& cell = level.cells[c];
        const ModuleMesh& mesh = moduleMesh(cell.module);
        const ModulePlacement placement{cell.x, cell.z, cell.rotation, level.cellSize};
        const Materials materials = cell.material.appliedTo(level.materials);
        const auto first = static_cast<std::uint32_t>(m_vertices.size());
        m_cellFirst.push_back(static_cast<int>(first));
        m_placements.push_back(placement);
        for (int i = 0; i < static_cast<int>(mesh.vertices().size()); ++i) {
            const ModuleVertex& mv = mesh.vertices()[i];
            LevelVertex v;
            v.position = placement.worldFromModulePoint(mv.position);
            v.normal = placement.worldFromModuleDirection(mv.normal);
            v.area = mv.area;
            v.albedo = materials[mv.group];
            v.group = mv.group;
            v.cell = c;
            v.local = i;
            v.patch = placement.worldFromModuleRect(mv.patch);
            v.localPatch = mv.patch;
            m_vertices.push_back(v);
        }
        for (const auto& t : mesh.triangles())
            m_triangles.push_back({first + t[0], first + t[1], first + t[2]});
    }
    m_cellFirst.push_back(static_cast<int>(m_vertices.size()));
}

const ModuleMesh& LevelMesh::moduleMesh(ModuleType type) const {
    return *m_modules[static_cast<int>(type)];
}

} // namespace mrt
