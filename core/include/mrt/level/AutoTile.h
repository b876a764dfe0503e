#pragma once

#include "mrt/geometry/Side.h"
#include "mrt/level/Level.h"

namespace mrt {

/// A module type with its rotation, as auto-tiling picks it.
struct TileChoice {
    ModuleType module = ModuleType::DeadEnd;
    int rotation = 0; ///< degrees clockwise seen from above
    bool operator==(const TileChoice& o) const = default;
};

/// The tile whose open sides are exactly `neighbours` (the sides with a painted cell beyond):
/// one -> dead_end facing it, two opposite -> corridor, two adjacent -> corner, three -> tee,
/// four -> cross. An isolated cell (no neighbour) gets a dead end open to the north, the
/// module that lets the least light escape.
TileChoice autoTile(SideSet neighbours);

/// The sides of cell (x, z) that have a cell beyond them.
SideSet occupiedNeighbours(const Level& level, int x, int z);

} // namespace mrt
