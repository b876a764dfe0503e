#include "mrt/level/ChangeSummary.h"

#include <algorithm>

namespace mrt {

void ChangeSummary::merge(const ChangeSummary& other) {
    layout = layout || other.layout;
    cellMaterials = cellMaterials || other.cellMaterials;
    lights = lights || other.lights;
    objects = objects || other.objects;
    materials = materials || other.materials;
    settings = settings || other.settings;
    name = name || other.name;
    for (const CellCoord& c : other.cells)
        if (std::find(cells.begin(), cells.end(), c) == cells.end())
            cells.push_back(c);
}

} // namespace mrt
