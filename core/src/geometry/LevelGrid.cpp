#include "mrt/geometry/LevelGrid.h"

#include "mrt/util/Check.h"

#include <algorithm>
#include <climits>

namespace mrt {

LevelGrid::LevelGrid(const Level& level) {
    if (level.cells.empty())
        return;
    int maxX = INT_MIN, maxZ = INT_MIN;
    m_minX = m_minZ = INT_MAX;
    for (const Cell& c : level.cells) {
        m_minX = std::min(m_minX, c.x);
        m_minZ = std::min(m_minZ, c.z);
        maxX = std::max(maxX, c.x);
        maxZ = std::max(maxZ, c.z);
    }
    m_width = maxX - m_minX + 1;
    m_depth = maxZ - m_minZ + 1;
    m_index.assign(static_cast<std::size_t>(m_width) * m_depth, -1);
    for (int i = 0; i < static_cast<int>(level.cells.size()); ++i) {
        const Cell& c = level.cells[i];
        int& slot = m_index[static_cast<std::size_t>(c.z - m_minZ) * m_width + (c.x - m_minX)];
        MRT_CHECK(slot < 0, "duplicate cell (%d, %d) reached the grid", c.x, c.z);
        slot = i;
        m_x.push_back(c.x);
        m_z.push_back(c.z);
        m_open.push_back(mrt::openSides(c.module, c.rotation));
    }
}

int LevelGrid::cellAt(int x, int z) const {
    int gx = x - m_minX, gz = z - m_minZ;
    if (gx < 0 || gz < 0 || gx >= m_width || gz >= m_depth)
        return -1;
    return m_index[static_cast<std::size_t>(gz) * m_width + gx];
}

int LevelGrid::neighbour(int cell, Side side) const {
    auto step = sideStep(side);
    return cellAt(m_x[cell] + step[0], m_z[cell] + step[1]);
}

bool LevelGrid::passable(int cell, Side side) const {
    if (!m_open[cell].has(side))
        return false;
    int n = neighbour(cell, side);
    return n < 0 || m_open[n].has(oppositeSide(side));
}

bool LevelGrid::escapes(int cell, Side side) const {
    return m_open[cell].has(side) && neighbour(cell, side) < 0;
}

} // namespace mrt
