#pragma once

#include "GpuTypes.h"
#include "RenderScene.h"

#include <vector>

namespace mrt::render {

/// Heat-map colour of t in [0, 1] (display-referred), the stops level.frag's heat() uses.
glm::vec3 heatColor(float t);

/// Flat-coloured overlay geometry for one frame.
struct OverlayGeometry {
    std::vector<ColorVertex> depthLines; ///< world space, depth tested (grid, object outlines)
    std::vector<ColorVertex> frontLines; ///< world space, always on top (gizmos, selection)
    std::vector<ColorVertex> screenTris; ///< clip space (x, y in -1..1), on top (legend)
};

/// Build the grid, light gizmos, selection box and (in the error view) the legend bar.
OverlayGeometry buildOverlay(const RenderScene& scene);

} // namespace mrt::render
