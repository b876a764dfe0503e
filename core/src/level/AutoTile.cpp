#include "mrt/level/AutoTile.h"

#include "mrt/util/Check.h"

namespace mrt {

TileChoice autoTile(SideSet neighbours) {
    if (neighbours.count() == 0)
        return {ModuleType::DeadEnd, 0};
    // The rule is "open exactly the painted sides": exactly one type and rotation does that
    // (the lowest rotation for the symmetric corridor and cross).
    for (ModuleType type : kAllModuleTypes)
        for (int rotation = 0; rotation < 360; rotation += 90)
            if (openSides(type, rotation) == neighbours)
                return {type, rotation};
    MRT_CHECK(false, "no module opens sides 0x%x", static_cast<unsigned>(neighbours.bits));
    return {};
}

SideSet occupiedNeighbours(const Level& level, int x, int z) {
    SideSet out;
    for (Side side : kAllSides) {
        const auto step = sideStep(side);
        if (level.findCell(x + step[0], z + step[1]) >= 0)
            out.add(side);
    }
    return out;
}

} // namespace mrt
