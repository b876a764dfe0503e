#pragma once

#include "Camera.h"
#include "GpuTypes.h"
#include "LitLevel.h"
#include "ViewMode.h"

#include "mrt/level/Level.h"

#include <vector>

namespace mrt::render {

/// A rectangle of framebuffer pixels: x, y from the top left.
struct PixelRect {
    int x = 0, y = 0, width = 0, height = 0;
};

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
    /// Framebuffer rectangles that opaque UI panels cover this frame: the level is not
    /// shaded there (on a CPU rasterizer the panels hide a third of the pixels).
    std::vector<PixelRect> covered;
};

} // namespace mrt::render
