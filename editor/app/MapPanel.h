#pragma once

namespace mrt::editor {

class EditorApp;

/// The top-down map: grid, modules with their walls, lights, objects and warnings. Editable
/// with the current tool; lights are dragged here too.
class MapPanel {
public:
    void draw(EditorApp& app);

private:
    int m_dragLight = -1;
    bool m_stroke = false;
    float m_zoom = 12.0f; ///< pixels per metre
    float m_panX = 0, m_panY = 0;
    bool m_centred = false;
};

} // namespace mrt::editor
