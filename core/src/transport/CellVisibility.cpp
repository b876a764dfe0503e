#include "mrt/transport/CellVisibility.h"

#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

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

void CellVisibility::flood(const LevelGrid& grid, int cx, int cz, std::vector<std::uint8_t>& seen,
                           std::vector<std::uint8_t>& reach) {
    const int w = grid.width(), d = grid.depth();
    // A straight line moves monotonically in x and in z, so every cell it reaches is reached
    // by a monotone path of clear steps: flood each quadrant with such paths (conservative).
    std::fill(seen.begin(), seen.end(), 0);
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
}

void CellVisibility::compute(const std::vector<int>& cells) {
    const LevelGrid& grid = m_grid;
    const int w = grid.width(), d = grid.depth();
    parallelFor(cells.size(), 8, [&](std::size_t begin, std::size_t end) {
        std::vector<std::uint8_t> reach(static_cast<std::size_t>(w) * d);
        std::vector<std::uint8_t> seen(static_cast<std::size_t>(w) * d);
        for (std::size_t i = begin; i < end; ++i) {
            const int c = cells[i];
            flood(grid, grid.cellX(c) - grid.minX(), grid.cellZ(c) - grid.minZ(), seen, reach);
            auto& list = m_visible[static_cast<std::size_t>(c)];
            list.clear();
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

CellVisibility::CellVisibility(const LevelGrid& grid) : m_grid(grid) {
    m_visible.resize(static_cast<std::size_t>(grid.cellCount()));
    m_recomputed.resize(static_cast<std::size_t>(grid.cellCount()));
    for (int c = 0; c < grid.cellCount(); ++c)
        m_recomputed[static_cast<std::size_t>(c)] = c;
    compute(m_recomputed);
}

CellVisibility::CellVisibility(const LevelGrid& grid, const CellVisibility& previous,
                               const std::vector<int>& kept)
    : m_grid(grid) {
    const int n = grid.cellCount();
    const int oldCount = previous.m_grid.cellCount();
    std::vector<int> newOf(static_cast<std::size_t>(oldCount), -1);
    for (int c = 0; c < n; ++c)
        if (kept[static_cast<std::size_t>(c)] >= 0)
            newOf[static_cast<std::size_t>(kept[static_cast<std::size_t>(c)])] = c;

    // Changed positions: cells rewritten or new here, and cells of the previous level that
    // are gone or rewritten. A cell must be recomputed when it saw such a position before
    // or sees it now: by symmetry, when a flood from the position reaches it, in the
    // previous grid (the stored set, where a cell stood there) or in this one.
    std::vector<std::uint8_t> affected(static_cast<std::size_t>(n), 0);
    std::set<std::pair<int, int>> positions;
    for (int c = 0; c < n; ++c)
        if (kept[static_cast<std::size_t>(c)] < 0) {
            affected[static_cast<std::size_t>(c)] = 1;
            positions.emplace(grid.cellX(c), grid.cellZ(c));
        }
    for (int o = 0; o < oldCount; ++o)
        if (newOf[static_cast<std::size_t>(o)] < 0)
            positions.emplace(previous.m_grid.cellX(o), previous.m_grid.cellZ(o));
    auto markReached = [&](const LevelGrid& g, int x, int z, const std::vector<int>* cellOf) {
        const int gx = x - g.minX(), gz = z - g.minZ(), w = g.width(), d = g.depth();
        if (gx < 0 || gz < 0 || gx >= w || gz >= d)
            return; // outside that grid's box: no cell there could see it
        std::vector<std::uint8_t> seen(static_cast<std::size_t>(w) * d), reach(seen.size());
        flood(g, gx, gz, seen, reach);
        for (int i = 0; i < w * d; ++i) {
            if (!seen[static_cast<std::size_t>(i)])
                continue;
            int other = g.cellAt(i % w + g.minX(), i / w + g.minZ());
            if (other >= 0 && cellOf)
                other = (*cellOf)[static_cast<std::size_t>(other)];
            if (other >= 0)
                affected[static_cast<std::size_t>(other)] = 1;
        }
    };
    for (const auto& [x, z] : positions) {
        markReached(grid, x, z, nullptr);
        const int o = previous.m_grid.cellAt(x, z);
        if (o >= 0) {
            for (int v : previous.m_visible[static_cast<std::size_t>(o)])
                if (newOf[static_cast<std::size_t>(v)] >= 0)
                    affected[static_cast<std::size_t>(newOf[static_cast<std::size_t>(v)])] = 1;
        } else {
            markReached(previous.m_grid, x, z, &newOf);
        }
    }

    m_visible.resize(static_cast<std::size_t>(n));
    for (int c = 0; c < n; ++c) {
        if (affected[static_cast<std::size_t>(c)]) {
            m_recomputed.push_back(c);
            continue;
        }
        // Unaffected: the same cells as before, renumbered (none of them changed).
        auto& list = m_visible[static_cast<std::size_t>(c)];
        for (int v : previous.m_visible[static_cast<std::size_t>(kept[static_cast<std::size_t>(c)])]) {
            const int now = newOf[static_cast<std::size_t>(v)];
            MRT_CHECK(now >= 0, "cell %d saw changed cell %d but was not recomputed", c, v);
            list.push_back(now);
        }
        std::sort(list.begin(), list.end());
    }
    compute(m_recomputed);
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

std::vector<int> cellsHolding(const Light& light, const LevelGrid& grid, double cellSize) {
    std::vector<int> out;
    const double fx = light.position.x / cellSize, fz = light.position.z / cellSize;
    const int x0 = static_cast<int>(std::floor(fx)), z0 = static_cast<int>(std::floor(fz));
    for (int x = x0 - 1; x <= x0 + 1; ++x)
        for (int z = z0 - 1; z <= z0 + 1; ++z) {
            if (fx < x || fx > x + 1 || fz < z || fz > z + 1)
                continue;
            if (const int c = grid.cellAt(x, z); c >= 0)
                out.push_back(c);
        }
    return out;
}

std::vector<int> cellsLitBy(const Light& light, const LevelGrid& grid,
                            const CellVisibility& visibility, double cellSize) {
    const std::vector<int> holding = cellsHolding(light, grid, cellSize);
    std::vector<char> mark(static_cast<std::size_t>(grid.cellCount()), 0);
    for (int c : holding)
        for (int v : visibility.potentiallyVisible(c))
            mark[static_cast<std::size_t>(v)] = 1;
    std::vector<int> out;
    for (int c = 0; c < grid.cellCount(); ++c)
        if (holding.empty() || mark[static_cast<std::size_t>(c)])
            out.push_back(c);
    return out;
}

} // namespace mrt
