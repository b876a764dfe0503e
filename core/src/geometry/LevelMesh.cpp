#include "mrt/geometry/LevelMesh.h"

#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>

namespace mrt {

LevelMesh::LevelMesh(const Level& level, int resolution)
    : m_resolution(resolution), m_cellSize(level.cellSize), m_grid(level) {
    for (ModuleType t : kAllModuleTypes)
        m_modules[static_cast<int>(t)] =
            std::make_unique<ModuleMesh>(t, resolution, level.cellSize);
    layOut(level);
    parallelFor(level.cells.size(), 16, [&](std::size_t begin, std::size_t end) {
        for (std::size_t c = begin; c < end; ++c)
            writeCell(level, static_cast<int>(c));
    });
}

const ModuleMesh& LevelMesh::moduleMesh(ModuleType type) const {
    return *m_modules[static_cast<int>(type)];
}

LevelMesh::CellKey LevelMesh::keyOf(const Level& level, const Cell& cell) const {
    const Materials a = cell.material.appliedTo(level.materials);
    return CellKey{cell.x, cell.z, cell.module, cell.rotation, a.floor, a.ceiling, a.wall};
}

void LevelMesh::layOut(const Level& level, std::size_t minVertices, std::size_t minTriangles) {
    const std::size_t n = level.cells.size();
    m_cellFirst.resize(n + 1);
    m_cellFirstTriangle.resize(n + 1);
    m_placements.resize(n);
    m_keys.resize(n);
    int vertices = 0, triangles = 0;
    for (std::size_t c = 0; c < n; ++c) {
        const Cell& cell = level.cells[c];
        const ModuleMesh& mesh = moduleMesh(cell.module);
        m_cellFirst[c] = vertices;
        m_cellFirstTriangle[c] = triangles;
        m_placements[c] = ModulePlacement{cell.x, cell.z, cell.rotation, level.cellSize};
        m_keys[c] = keyOf(level, cell);
        vertices += static_cast<int>(mesh.vertices().size());
        triangles += static_cast<int>(mesh.triangles().size());
    }
    m_cellFirst[n] = vertices;
    m_cellFirstTriangle[n] = triangles;
    // Headroom, so that cells placed later append without moving everything.
    const auto nv = static_cast<std::size_t>(vertices), nt = static_cast<std::size_t>(triangles);
    if (m_vertices.capacity() < nv)
        m_vertices.reserve(nv + nv / 16);
    if (m_triangles.capacity() < nt)
        m_triangles.reserve(nt + nt / 16);
    m_vertices.resize(std::max(nv, minVertices));
    m_triangles.resize(std::max(nt, minTriangles));
}

void LevelMesh::writeCell(const Level& level, int c) {
    const Cell& cell = level.cells[c];
    const ModuleMesh& mesh = moduleMesh(cell.module);
    const ModulePlacement& placement = m_placements[c];
    const Materials materials = cell.material.appliedTo(level.materials);
    const auto first = static_cast<std::uint32_t>(m_cellFirst[c]);
    LevelVertex* out = m_vertices.data() + first;
    for (int i = 0; i < static_cast<int>(mesh.vertices().size()); ++i) {
        const ModuleVertex& mv = mesh.vertices()[i];
        LevelVertex& v = out[i];
        v.position = placement.worldFromModulePoint(mv.position);
        v.normal = placement.worldFromModuleDirection(mv.normal);
        v.area = mv.area;
        v.albedo = materials[mv.group];
        v.group = mv.group;
        v.cell = c;
        v.local = i;
    }
    auto* tri = m_triangles.data() + m_cellFirstTriangle[c];
    for (const auto& t : mesh.triangles())
        *tri++ = {first + t[0], first + t[1], first + t[2]};
}

std::vector<int> LevelMesh::unchangedCells(const Level& level) const {
    std::vector<int> kept(level.cells.size(), -1);
    for (std::size_t c = 0; c < level.cells.size(); ++c) {
        const Cell& cell = level.cells[c];
        const int old = m_grid.cellAt(cell.x, cell.z);
        if (old >= 0 && m_keys[old] == keyOf(level, cell))
            kept[c] = old;
    }
    return kept;
}

std::vector<int> LevelMesh::update(const Level& level) {
    MRT_CHECK(level.cellSize == m_cellSize, "mesh update to cell size %g from %g",
              level.cellSize, m_cellSize);
    std::vector<int> kept = unchangedCells(level);
    const int oldCount = cellCount();
    const int newCount = static_cast<int>(level.cells.size());

    // In place: kept cells stay where they are and every rewritten old cell has the same
    // number of vertices and triangles as before; new cells come after the old ones.
    bool inPlace = newCount >= oldCount;
    for (int c = 0; c < newCount && inPlace; ++c) {
        if (kept[c] == c || (kept[c] < 0 && c >= oldCount))
            continue; // stays where it is, or is appended
        if (kept[c] >= 0) {
            inPlace = false; // a kept cell that moved index
            continue;
        }
        const ModuleMesh& mesh = moduleMesh(level.cells[c].module); // rewritten in place?
        inPlace = static_cast<int>(mesh.vertices().size()) == cellVertexCount(c) &&
                  static_cast<int>(mesh.triangles().size()) ==
                      m_cellFirstTriangle[c + 1] - m_cellFirstTriangle[c];
    }

    std::vector<int> rewrite;
    for (int c = 0; c < newCount; ++c)
        if (kept[c] < 0)
            rewrite.push_back(c);

    bool ordered = true; // kept cells in their old order: they can slide within the arrays
    for (int c = 0, last = -1; c < newCount; ++c)
        if (kept[c] >= 0) {
            ordered = ordered && kept[c] > last;
            last = kept[c];
        }

    if (inPlace) {
        layOut(level); // same offsets for the old cells; room for appended ones
    } else if (ordered) {
        // Slide the kept ranges to their new offsets inside the arrays: ranges moving down
        // in increasing order, ranges moving up in decreasing order, so no range is
        // overwritten before it moved (ranges keep their order, so a range's destination
        // never overlaps the source of one still to move). Costs what lies after the edit.
        const std::vector<int> oldFirst = m_cellFirst, oldFirstTriangle = m_cellFirstTriangle;
        layOut(level, m_vertices.size(), m_triangles.size());
        auto slide = [&](int c) {
            const int old = kept[c];
            const int n = oldFirst[old + 1] - oldFirst[old];
            const int from = oldFirst[old], to = m_cellFirst[c];
            LevelVertex* v = m_vertices.data();
            if (to < from)
                std::copy(v + from, v + from + n, v + to);
            else if (to > from)
                std::copy_backward(v + from, v + from + n, v + to + n);
            for (int i = 0; i < n; ++i)
                v[to + i].cell = c;
            const int t0 = oldFirstTriangle[old], nt = oldFirstTriangle[old + 1] - t0;
            const int t1 = m_cellFirstTriangle[c];
            const auto shift = static_cast<std::uint32_t>(to - from);
            auto* t = m_triangles.data();
            if (t1 <= t0)
                for (int i = 0; i < nt; ++i)
                    for (int k = 0; k < 3; ++k)
                        t[t1 + i][k] = t[t0 + i][k] + shift;
            else
                for (int i = nt - 1; i >= 0; --i)
                    for (int k = 0; k < 3; ++k)
                        t[t1 + i][k] = t[t0 + i][k] + shift;
        };
        for (int c = 0; c < newCount; ++c)
            if (kept[c] >= 0 && m_cellFirst[c] <= oldFirst[kept[c]] &&
                (kept[c] != c || m_cellFirst[c] != oldFirst[c] ||
                 m_cellFirstTriangle[c] != oldFirstTriangle[c])) // else: nothing to move
                slide(c);
        for (int c = newCount - 1; c >= 0; --c)
            if (kept[c] >= 0 && m_cellFirst[c] > oldFirst[kept[c]])
                slide(c);
        m_vertices.resize(static_cast<std::size_t>(m_cellFirst[newCount]));
        m_triangles.resize(static_cast<std::size_t>(m_cellFirstTriangle[newCount]));
    } else {
        // Cells reordered: copy the kept ranges into a fresh layout, in the spare arrays of
        // the last such copy (already paged in: a fresh allocation of this size costs more
        // page faults than the copy itself).
        m_vertices.swap(m_spareVertices);
        m_triangles.swap(m_spareTriangles);
        const std::vector<LevelVertex>& oldVertices = m_spareVertices;
        const std::vector<std::array<std::uint32_t, 3>>& oldTriangles = m_spareTriangles;
        const std::vector<int> oldFirst = m_cellFirst, oldFirstTriangle = m_cellFirstTriangle;
        layOut(level);
        parallelFor(static_cast<std::size_t>(newCount), 32,
                    [&](std::size_t begin, std::size_t end) {
            for (std::size_t c = begin; c < end; ++c) {
                const int old = kept[c];
                if (old < 0)
                    continue;
                const int n = oldFirst[old + 1] - oldFirst[old];
                LevelVertex* dst = m_vertices.data() + m_cellFirst[c];
                std::copy_n(oldVertices.data() + oldFirst[old], n, dst);
                for (int i = 0; i < n; ++i)
                    dst[i].cell = static_cast<int>(c);
                const int t0 = oldFirstTriangle[old];
                const int nt = oldFirstTriangle[old + 1] - t0;
                const auto shift = static_cast<std::uint32_t>(m_cellFirst[c] - oldFirst[old]);
                auto* tri = m_triangles.data() + m_cellFirstTriangle[c];
                for (int t = 0; t < nt; ++t)
                    for (int k = 0; k < 3; ++k)
                        tri[t][k] = oldTriangles[t0 + t][k] + shift;
            }
        });
    }
    m_grid = LevelGrid(level);
    parallelFor(rewrite.size(), 8, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
            writeCell(level, rewrite[i]);
    });
    return kept;
}

} // namespace mrt
