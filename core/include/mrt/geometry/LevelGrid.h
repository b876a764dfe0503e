#pragma once

#include "mrt/geometry/Side.h"
#include "mrt/level/Level.h"

#include <vector>

namespace mrt {

/// The level's cells on a dense grid over their bounding box: neighbour and open-side queries.
class LevelGrid {
public:
    explicit LevelGrid(const Level& level);

    int minX() const { return m_minX; }
    int minZ() const { return m_minZ; }
    int width() const { return m_width; }
    int depth() const { return m_depth; }
    int cellCount() const { return static_cast<int>(m_open.size()); }

    /// Index into Level::cells of the cell at (x, z), or -1 (also outside the box).
    int cellAt(int x, int z) const;
    /// Grid coordinates of a cell.
    int cellX(int cell) const { return m_x[cell]; }
    int cellZ(int cell) const { return m_z[cell]; }
    /// World-frame open sides of a cell (its type's sides, rotated).
    SideSet openSides(int cell) const { return m_open[cell]; }
    /// The neighbouring cell across `side`, or -1.
    int neighbour(int cell, Side side) const;
    /// True when light can cross this side of the cell: open here and, if a neighbour
    /// exists, open there too. A side that opens onto no cell lets light escape.
    bool passable(int cell, Side side) const;
    /// True when the side is open but no cell lies beyond it: light escapes the level.
    bool escapes(int cell, Side side) const;

private:
    int m_minX = 0, m_minZ = 0, m_width = 0, m_depth = 0;
    std::vector<int> m_index; ///< width*depth, -1 where no cell
    std::vector<int> m_x, m_z;
    std::vector<SideSet> m_open;
};

} // namespace mrt
