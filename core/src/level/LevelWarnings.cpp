#include "mrt/level/LevelWarnings.h"
#include "mrt/util/Text.h"

#include "mrt/geometry/LevelGrid.h"

#include <cmath>

namespace mrt {
namespace {

/// Grid coordinate of the cell containing world coordinate `v` (a point on a boundary
/// belongs to the cell above it).
int cellCoordinate(double v, double cellSize) {
    return static_cast<int>(std::floor(v / cellSize));
}

} // namespace

const char* warningKindName(WarningKind kind) {
    switch (kind) {
    case WarningKind::LightEscapes: return "light_escapes";
    case WarningKind::LightInWall: return "light_in_wall";
    case WarningKind::LightOutside: return "light_outside";
    case WarningKind::ObjectOutside: return "object_outside";
    }
    return "?";
}

std::vector<LevelWarning> levelWarnings(const Level& level) {
    std::vector<LevelWarning> out;
    const LevelGrid grid(level);
    const double s = level.cellSize;

    // Open sides that lead nowhere: no cell beyond, or the cell beyond has a wall there (its
    // wall faces away, so light reaching it is lost just the same).
    for (int c = 0; c < grid.cellCount(); ++c) {
        const Cell& cell = level.cells[static_cast<std::size_t>(c)];
        for (Side side : kAllSides) {
            if (!grid.openSides(c).has(side))
                continue;
            const int n = grid.neighbour(c, side);
            if (n >= 0 && grid.openSides(n).has(oppositeSide(side)))
                continue;
            LevelWarning w;
            w.kind = WarningKind::LightEscapes;
            w.cellX = cell.x;
            w.cellZ = cell.z;
            w.side = side;
            if (n < 0) {
                w.message = "cell " + cellText(cell.x, cell.z) + ": the open " + sideName(side) +
                            " side has no neighbour: light escapes there";
            } else {
                const Cell& other = level.cells[static_cast<std::size_t>(n)];
                w.message = "cell " + cellText(cell.x, cell.z) + ": the open " + sideName(side) +
                            " side meets the wall of cell " + cellText(other.x, other.z) +
                            ": light escapes there";
            }
            out.push_back(std::move(w));
        }
    }

    const double margin = kLightSurfaceMargin * s;
    for (std::size_t i = 0; i < level.lights.size(); ++i) {
        const Vec3& p = level.lights[i].position;
        int x = cellCoordinate(p.x, s), z = cellCoordinate(p.z, s);
        int c = grid.cellAt(x, z);
        // A light on (or within the margin outside) the boundary of a cell whose square the
        // rounding put it next to belongs to that cell: on its outer wall, not outside.
        for (int dz = -1; dz <= 1 && c < 0; ++dz)
            for (int dx = -1; dx <= 1 && c < 0; ++dx) {
                const int n = grid.cellAt(x + dx, z + dz);
                if (n >= 0 && p.x >= (x + dx) * s - margin && p.x <= (x + dx + 1) * s + margin &&
                    p.z >= (z + dz) * s - margin && p.z <= (z + dz + 1) * s + margin) {
                    c = n;
                    x += dx;
                    z += dz;
                }
            }
        const std::string name = "light " + std::to_string(i) + " at " + exactText(p);
        LevelWarning w;
        w.index = static_cast<int>(i);
        w.cellX = x;
        w.cellZ = z;
        if (c < 0 || p.y < 0 || p.y > s) {
            w.kind = WarningKind::LightOutside;
            w.message = name + " is outside every cell: it lights nothing";
            out.push_back(std::move(w));
            continue;
        }
        // Distance to each closed side's wall, and to the floor and ceiling.
        const double local[4] = {p.z - z * s, (x + 1) * s - p.x, (z + 1) * s - p.z, p.x - x * s};
        const SideSet open = grid.openSides(c);
        std::optional<Side> wall;
        for (Side side : kAllSides) {
            if (local[static_cast<int>(side)] >= margin)
                continue;
            // The wall on this boundary may belong to either cell.
            const int n = grid.neighbour(c, side);
            if (!open.has(side) || (n >= 0 && !grid.openSides(n).has(oppositeSide(side))))
                wall = side;
        }
        if (wall || p.y < margin || p.y > s - margin) {
            w.kind = WarningKind::LightInWall;
            w.side = wall;
            const std::string where = wall ? std::string("the ") + sideName(*wall) + " wall"
                                           : (p.y < margin ? "the floor" : "the ceiling");
            w.message = name + " is inside " + where + " of cell " + cellText(x, z) +
                        " (closer than " + exactText(margin) + " m)";
            out.push_back(std::move(w));
        }
    }

    for (std::size_t i = 0; i < level.objects.size(); ++i) {
        const Vec3& p = level.objects[i].position;
        const int x = cellCoordinate(p.x, s), z = cellCoordinate(p.z, s);
        if (grid.cellAt(x, z) >= 0 && p.y >= 0 && p.y <= s)
            continue;
        LevelWarning w;
        w.kind = WarningKind::ObjectOutside;
        w.index = static_cast<int>(i);
        w.cellX = x;
        w.cellZ = z;
        w.message = "object " + std::to_string(i) + " at " + exactText(p) +
                    " is outside the level: no probe lights it";
        out.push_back(std::move(w));
    }
    return out;
}

} // namespace mrt
