#pragma once

#include "mrt/geometry/LevelGrid.h"
#include "mrt/level/Level.h"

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

/// Cell-to-cell potential visibility of a level, computed on its grid. The relation is
/// symmetric (a reversed line crosses the same sides), which is what lets an edit be
/// followed locally: a cell's set changes only when it can see the edited position before
/// or after the edit.
class CellVisibility {
public:
    explicit CellVisibility(const LevelGrid& grid);
    /// The visibility of `grid` after a layout edit of the level `previous` was computed for:
    /// `kept[c]` is cell c's index in the previous grid where the cell is unchanged, else -1
    /// (LevelMesh::unchangedCells). Recomputes only the cells that can see a changed position.
    CellVisibility(const LevelGrid& grid, const CellVisibility& previous,
                   const std::vector<int>& kept);

    /// Cells that may see `cell` (itself included), in increasing index order.
    const std::vector<int>& potentiallyVisible(int cell) const { return m_visible[cell]; }
    /// Classification of a pair from potentiallyVisible (a cell with itself is Clear).
    CellPairVisibility classify(int a, int b) const;
    /// After the edit constructor: the cells whose set was recomputed (they see a changed
    /// position), increasing; every cell after the first constructor.
    const std::vector<int>& recomputed() const { return m_recomputed; }

private:
    /// Mark in `seen` (one byte per position of `grid`) every position a straight line from
    /// grid position (gx, gz) may reach; `reach` is scratch of the same size.
    static void flood(const LevelGrid& grid, int gx, int gz, std::vector<std::uint8_t>& seen,
                      std::vector<std::uint8_t>& reach);
    /// Compute the sets of the listed cells.
    void compute(const std::vector<int>& cells);

    LevelGrid m_grid;
    std::vector<std::vector<int>> m_visible;
    std::vector<int> m_recomputed;
};

/// The cells whose closed square holds the light (a light on a side or corner is in all of
/// them); none when it is outside every cell.
std::vector<int> cellsHolding(const Light& light, const LevelGrid& grid, double cellSize);

/// The cells a light can reach in a straight line: the potentially visible set of every cell
/// whose closed square holds it; every cell when it is in none. Exact: a hidden cell gets no
/// direct light at all.
std::vector<int> cellsLitBy(const Light& light, const LevelGrid& grid,
                            const CellVisibility& visibility, double cellSize);

} // namespace mrt
