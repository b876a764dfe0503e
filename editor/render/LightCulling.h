#pragma once

#include "GpuTypes.h"

#include "mrt/level/Level.h"

#include <cstdint>
#include <vector>

namespace mrt::render {

/// Which lights can reach each cell, as a bit mask per cell, so the fragment shader loops
/// only over those (in a maze most lights are behind walls). Walls are full height, so a
/// light reaches a cell only along a straight line in the ground plane that crosses open
/// sides: rays from the light to points around and inside the cell decide it (16 per side,
/// 3x3 inside, 1 cm in from the walls). A light outside every cell reaches all cells.
/// Bit 16 + i marks light i's own cell: a cell is a convex box, so nothing shadows its
/// surfaces from a light inside it and the shader skips the shadow map there.
class LightCulling {
public:
    /// Bring the masks up to date: rows of moved or changed lights, all rows when
    /// `layoutChanged`.
    void update(const Level& level, bool layoutChanged);
    /// Bit i set: light i may light the cell (index into Level::cells); bit 16 + i: the cell
    /// holds light i (no shadow lookup needed).
    const std::vector<std::uint32_t>& cellMasks() const { return m_masks; }
    /// True when light `light` may reach cell `cell`.
    bool reaches(int light, int cell) const { return (m_masks[cell] >> light) & 1u; }
    /// True when light `light` is inside cell `cell`.
    bool home(int light, int cell) const { return (m_masks[cell] >> (16 + light)) & 1u; }

private:
    struct Row {
        bool valid = false;
        Vec3 position;
        std::vector<bool> visible; ///< per cell
        int home = -1;             ///< the cell holding the light, or -1
    };
    std::vector<Row> m_rows;
    std::vector<std::uint32_t> m_masks;
};

} // namespace mrt::render
