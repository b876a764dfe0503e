#include "mrt/level/Level.h"

#include "mrt/util/Check.h"

namespace mrt {

const char* surfaceGroupName(SurfaceGroup group) {
    switch (group) {
    case SurfaceGroup::Floor: return "floor";
    case SurfaceGroup::Ceiling: return "ceiling";
    case SurfaceGroup::Wall: return "wall";
    }
    MRT_CHECK(false, "invalid surface group %d", static_cast<int>(group));
    return "";
}

Materials MaterialOverride::appliedTo(const Materials& base) const {
    Materials out = base;
    if (floor)
        out.floor = *floor;
    if (ceiling)
        out.ceiling = *ceiling;
    if (wall)
        out.wall = *wall;
    return out;
}

int Level::findCell(int x, int z) const {
    for (std::size_t i = 0; i < cells.size(); ++i)
        if (cells[i].x == x && cells[i].z == z)
            return static_cast<int>(i);
    return -1;
}

bool Light::operator==(const Light& o) const {
    if (type != o.type || position != o.position || intensity != o.intensity || extra != o.extra)
        return false;
    return type != LightType::Spot ||
           (direction == o.direction && innerAngle == o.innerAngle && outerAngle == o.outerAngle);
}

bool Level::operator==(const Level& o) const {
    return name == o.name && cellSize == o.cellSize && materials == o.materials &&
           materials.extra == o.materials.extra && cells == o.cells && lights == o.lights &&
           objects == o.objects && settings == o.settings && extra == o.extra;
}

Vec3 Level::albedo(int cellIndex, SurfaceGroup group) const {
    MRT_CHECK(cellIndex >= 0 && static_cast<std::size_t>(cellIndex) < cells.size(),
              "cell index %d out of range (%zu cells)", cellIndex, cells.size());
    return cells[static_cast<std::size_t>(cellIndex)].material.appliedTo(materials)[group];
}

} // namespace mrt
