#pragma once

namespace mrt::editor {

class EditorApp;

/// The menu bar: File (new, open, recent, save, save as, quit), Edit (undo, redo), View, Help.
class MainMenu {
public:
    void draw(EditorApp& app);
};

} // namespace mrt::editor
