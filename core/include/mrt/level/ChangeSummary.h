#pragma once

#include "mrt/level/Command.h"

#include <vector>

namespace mrt {

/// What an edit touched, for the runtime to update only that: which parts of the level, and
/// the coordinates of every cell added, removed or changed (type, rotation or material).
struct ChangeSummary {
    bool layout = false;          ///< a cell was added, removed or changed type or rotation
    bool cellMaterials = false;   ///< a cell's material override changed
    bool lights = false;          ///< a light was added, removed or changed
    bool objects = false;         ///< a dynamic object was added, removed or changed
    bool materials = false;       ///< the level-wide materials changed
    bool settings = false;        ///< the level's settings changed
    bool name = false;            ///< the level's name changed
    std::vector<CellCoord> cells; ///< each changed cell once, in first-change order

    /// True when nothing is flagged.
    bool empty() const {
        return !layout && !cellMaterials && !lights && !objects && !materials && !settings && !name;
    }
    /// Add what `other` touched.
    void merge(const ChangeSummary& other);
};

} // namespace mrt
