#pragma once

namespace mrt::editor {

class EditorApp;

/// Add / remove point and spot lights; edit colour, intensity, position and cone angles.
class LightsPanel {
public:
    void draw(EditorApp& app);
};

} // namespace mrt::editor
