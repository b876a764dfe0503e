#pragma once

namespace mrt::editor {

class EditorApp;

/// The five modules with a preview of their open sides at the current rotation, and the tools.
class PalettePanel {
public:
    void draw(EditorApp& app);
};

} // namespace mrt::editor
