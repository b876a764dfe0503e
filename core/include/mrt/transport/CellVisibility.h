#pragma once

#include "mrt/geometry/LevelGrid.h"

#include <cstdint>
#include <vector>

namespace mrt {

/// How surfaces of two cells can see each other. Walls are full-height slabs on cell sides,
/// so 3D visibility between two points equals 2D visibility of their projections on the grid.
enum class CellPairVisibility : std::uint8_t {
    Hidden,  ///< no straight line joins the two cells through open sides: nothing to trace
    Partial, ///< some lines may be blocked: trace rays
    Clear,   ///< no wall inside their bounding rectangle: the region is convex, nothing blocks
};

/// Cell-to-cell potential visibility of a level, computed on its grid.
class CellVisibility {
public:
    explicit CellVisibility(const LevelGrid& grid);

    /// Cells that may see `cell` (itself included), in increasing index order.
    const std::vector<int>& potentiallyVisible(int cell) const { return m_visible[cell]; }
    /// Classification of a pair from potentiallyVisible (a cell with itself is Clear).
    CellPairVisibility classify(int a, int b) const;

private:
    const LevelGrid& m_grid;
    std::vector<std::vector<int>> m_visible;
};

} // namespace mrt
