#pragma once

namespace mrt::editor {

class EditorApp;

/// GI settings (method, k, depth, basis, tolerance, resolution), view mode, exposure, timings per
/// stage.
class GiPanel {
public:
    void draw(EditorApp& app);
};

} // namespace mrt::editor
