#pragma once

#include <optional>
#include <string>
#include <vector>

namespace mrt::editor {

class EditorApp;

/// An in-app file browser (ImGui modal) for Open and Save As: folders and *.json files of
/// the current folder, a file name field (Enter accepts), parent folder navigation.
class FileBrowser {
public:
    enum class Mode { Open, Save };

    /// Show the browser, starting in the folder of `startPath` (or the working folder).
    void open(Mode mode, const std::string& startPath);
    bool isOpen() const { return m_open; }
    Mode mode() const { return m_mode; }
    /// Draw the browser when open; the chosen path, once, when the user accepts.
    std::optional<std::string> draw(EditorApp& app);
    /// Accept the file name as if Enter was pressed in it (a key press ImGui missed).
    void requestAccept() { m_acceptRequested = true; }
    void close() { m_open = false; }

private:
    void list();

    bool m_open = false;
    bool m_justOpened = false;
    bool m_acceptRequested = false;
    Mode m_mode = Mode::Open;
    std::string m_folder;
    char m_name[512] = {};
    std::vector<std::string> m_folders, m_files;
};

} // namespace mrt::editor
