#pragma once

#include "Camera.h"
#include "GpuTypes.h"
#include "LitLevel.h"
#include "ViewMode.h"

#include "mrt/level/Level.h"

#include <vector>

namespace mrt::render {

/// Everything one frame shows: the level being edited (drawn as it is now), the newest
/// relight (possibly of an older snapshot), the camera and the view options.
struct RenderScene {
    const Level* level = nullptr;
    LitLevel lit;
    int resolution = 8; ///< GI vertex grid: quads per face edge
    Camera camera;
    ViewMode view = ViewMode::Full;
    float exposure = 1.0f; ///< linear scale on radiance before tone mapping
    int selectedCell = -1; ///< index into level->cells, highlighted
    int hoveredCell = -1;
    int selectedLight = -1;  ///< index into level->lights, its gizmo highlighted
    int selectedObject = -1; ///< index into level->objects, tinted
    bool showGrid = true;
    bool showGizmos = true;
    /// Extra overlay lines in world space (tool previews), display-referred colours.
    std::vector<ColorVertex> extraLines;
};

} // namespace mrt::render
