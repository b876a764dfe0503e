#pragma once

namespace mrt::editor {

class EditorApp;

/// Add / remove dynamic spheres; edit position and radius.
class ObjectsPanel {
public:
    void draw(EditorApp& app);
};

} // namespace mrt::editor
