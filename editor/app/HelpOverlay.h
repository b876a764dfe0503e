#pragma once

namespace mrt::editor {

class EditorApp;

/// F1: every shortcut and camera control.
class HelpOverlay {
public:
    void draw(EditorApp& app);
};

} // namespace mrt::editor
