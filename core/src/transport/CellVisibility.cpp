#include "mrt/transport/CellVisibility.h"

#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <cstdlib>

namespace mrt {

namespace {

/// True when nothing blocks a step from grid position (x, z) across `side`. Positions
/// without a cell are empty space: they block nothing.
bool stepClear(const LevelGrid& g, int x, int z, Side side) {
    const int here = g.cellAt(x, z);
    const auto step = sideStep(side);
    const int there = g.cellAt(x + step[0], z + step[1]);
    if (here >= 0 && !g.openSides(here).has(side))
        return false;
    if (there >= 0 && !g.openSides(there).has(oppositeSide(side)))
        return false;
    return true;
}

} // namespace

CellVisibility::CellVisibility(const LevelGrid& grid) : m_grid(grid) {
    const int n = grid.cellCount();
    m_visible.resize(n);
    const int w = grid.width(), d = grid.depth();
    // A straight line moves monotonically in x and in z, so every cell it reaches is reached
    // by a monotone path of clear steps: flood each quadrant with such paths (conservative).
    parallelFor(n, 8, [&](std::size_t begin, std::size_t end) {
        std::vector<std::uint8_t> reach(static_cast<std::size_t>(w) * d);
        std::vector<std::uint8_t> seen(static_cast<std::size_t>(w) * d);
        for (std::size_t c = begin; c < end; ++c) {
            std::fill(seen.begin(), seen.end(), 0);
            const int cx = grid.cellX(static_cast<int>(c)) - grid.minX();
            const int cz = grid.cellZ(static_cast<int>(c)) - grid.minZ();
            for (int sx : {-1, 1})
                for (int sz : {-1, 1}) {
                    std::fill(reach.begin(), reach.end(), 0);
                    const Side stepX = sx > 0 ? Side::East : Side::West;
                    const Side stepZ = sz > 0 ? Side::South : Side::North;
                    for (int gz = cz; gz >= 0 && gz < d; gz += sz)
                        for (int gx = cx; gx >= 0 && gx < w; gx += sx) {
                            bool r = gx == cx && gz == cz;
                            const int x = gx + grid.minX(), z = gz + grid.minZ();
                            if (!r && gx != cx && reach[gz * w + gx - sx] &&
                                stepClear(grid, x - sx, z, stepX))
                                r = true;
                            if (!r && gz != cz && reach[(gz - sz) * w + gx] &&
                                stepClear(grid, x, z - sz, stepZ))
                                r = true;
                            if (r) {
                                reach[gz * w + gx] = 1;
                                seen[gz * w + gx] = 1;
                            }
                        }
                }
            auto& list = m_visible[c];
            for (int gz = 0; gz < d; ++gz)
                for (int gx = 0; gx < w; ++gx)
                    if (seen[gz * w + gx]) {
                        const int other = grid.cellAt(gx + grid.minX(), gz + grid.minZ());
                        if (other >= 0)
                            list.push_back(other);
                    }
            std::sort(list.begin(), list.end());
        }
    });
}

CellPairVisibility CellVisibility::classify(int a, int b) const {
    const auto& list = m_visible[a];
    if (!std::binary_search(list.begin(), list.end(), b))
        return CellPairVisibility::Hidden;
    const int x0 = std::min(m_grid.cellX(a), m_grid.cellX(b));
    const int x1 = std::max(m_grid.cellX(a), m_grid.cellX(b));
    const int z0 = std::min(m_grid.cellZ(a), m_grid.cellZ(b));
    const int z1 = std::max(m_grid.cellZ(a), m_grid.cellZ(b));
    for (int z = z0; z <= z1; ++z)
        for (int x = x0; x <= x1; ++x) {
            if (x < x1 && !stepClear(m_grid, x, z, Side::East))
                return CellPairVisibility::Partial;
            if (z < z1 && !stepClear(m_grid, x, z, Side::South))
                return CellPairVisibility::Partial;
        }
    return CellPairVisibility::Clear;
}

} // namespace mrt
