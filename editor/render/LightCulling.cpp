#include "LightCulling.h"

#include "mrt/geometry/LevelGrid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace mrt::render {

namespace {

/// True when the segment a -> b in the ground plane (x, z) crosses only open sides.
bool segmentClear(const LevelGrid& grid, double s, double ax, double az, double bx, double bz) {
    int cx = static_cast<int>(std::floor(ax / s)), cz = static_cast<int>(std::floor(az / s));
    const int tx = static_cast<int>(std::floor(bx / s)), tz = static_cast<int>(std::floor(bz / s));
    const double dx = bx - ax, dz = bz - az;
    const int sx = dx > 0 ? 1 : -1, sz = dz > 0 ? 1 : -1;
    // Parameter of the next vertical / horizontal grid line, and the step between them.
    double nextX = dx != 0 ? (((sx > 0 ? cx + 1 : cx) * s) - ax) / dx : 1e30;
    double nextZ = dz != 0 ? (((sz > 0 ? cz + 1 : cz) * s) - az) / dz : 1e30;
    const double stepX = dx != 0 ? s / std::abs(dx) : 1e30,
                 stepZ = dz != 0 ? s / std::abs(dz) : 1e30;
    for (int guard = 0; guard < 4096 && (cx != tx || cz != tz); ++guard) {
        Side side;
        int nx = cx, nz = cz;
        if (nextX < nextZ) {
            side = sx > 0 ? Side::East : Side::West;
            nx += sx;
            nextX += stepX;
        } else {
            side = sz > 0 ? Side::South : Side::North;
            nz += sz;
            nextZ += stepZ;
        }
        const int a = grid.cellAt(cx, cz), b = grid.cellAt(nx, nz);
        if (a >= 0 && !grid.openSides(a).has(side))
            return false;
        if (b >= 0 && !grid.openSides(b).has(oppositeSide(side)))
            return false;
        cx = nx;
        cz = nz;
    }
    return true;
}

bool lightReaches(const LevelGrid& grid, double s, const Vec3& p, int cx, int cz) {
    const double inset = 0.01, lo = inset, hi = s - inset;
    const int perSide = 16;
    auto clear = [&](double u, double v) {
        return segmentClear(grid, s, p.x, p.z, cx * s + u, cz * s + v);
    };
    for (int k = 0; k < perSide; ++k) {
        const double t = lo + (hi - lo) * (k + 0.5) / perSide;
        if (clear(t, lo) || clear(t, hi) || clear(lo, t) || clear(hi, t))
            return true;
    }
    for (int j = 1; j <= 3; ++j)
        for (int i = 1; i <= 3; ++i)
            if (clear(s * i / 4.0, s * j / 4.0))
                return true;
    return false;
}

} // namespace

void LightCulling::update(const Level& level, bool layoutChanged) {
    const int lights = std::min<int>(static_cast<int>(level.lights.size()), kMaxLights);
    const int cells = static_cast<int>(level.cells.size());
    m_rows.resize(lights);
    const LevelGrid grid(level);
    const double s = level.cellSize;
    for (int i = 0; i < lights; ++i) {
        Row& row = m_rows[i];
        const Vec3& p = level.lights[i].position;
        if (row.valid && !layoutChanged && row.position == p &&
            static_cast<int>(row.visible.size()) == cells)
            continue;
        row.valid = true;
        row.position = p;
        row.visible.assign(cells, true);
        row.home = -1;
        const int home = grid.cellAt(static_cast<int>(std::floor(p.x / s)),
                                     static_cast<int>(std::floor(p.z / s)));
        if (home < 0 || p.y < 0 || p.y > s)
            continue; // outside every cell: no culling
        row.home = home;
        for (int c = 0; c < cells; ++c)
            row.visible[c] =
                c == home || lightReaches(grid, s, p, level.cells[c].x, level.cells[c].z);
    }
    m_masks.assign(std::max(cells, 1), 0u);
    static_assert(kMaxLights <= 16, "two 16-bit masks share one uint");
    for (int i = 0; i < lights; ++i) {
        for (int c = 0; c < cells; ++c)
            if (m_rows[i].visible[c])
                m_masks[c] |= 1u << i;
        if (m_rows[i].home >= 0)
            m_masks[m_rows[i].home] |= 1u << (16 + i);
    }
}

} // namespace mrt::render
