#pragma once

namespace mrt::editor {

class EditorApp;

/// Bottom line: fps, GI milliseconds, warnings, file name with a dirty mark, messages.
class StatusBar {
public:
    void draw(EditorApp& app);
};

} // namespace mrt::editor
