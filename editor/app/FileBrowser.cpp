#include "FileBrowser.h"

#include "EditorApp.h"

#include <imgui.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace fs = std::filesystem;

namespace mrt::editor {

void FileBrowser::open(Mode mode, const std::string& startPath) {
    m_mode = mode;
    m_open = true;
    m_justOpened = true;
    std::error_code ec;
    fs::path start = startPath.empty() ? fs::current_path(ec) : fs::absolute(startPath, ec);
    if (!startPath.empty() && !fs::is_directory(start, ec)) {
        std::snprintf(m_name, sizeof m_name, "%s", start.filename().string().c_str());
        start = start.parent_path();
    } else {
        m_name[0] = '\0'; // untitled: the user types a name (or a whole path)
    }
    m_folder = start.string();
    list();
}

void FileBrowser::list() {
    m_folders.clear();
    m_files.clear();
    std::error_code ec;
    for (const auto& e :
         fs::directory_iterator(m_folder, fs::directory_options::skip_permission_denied, ec)) {
        const std::string name = e.path().filename().string();
        if (name.empty() || name[0] == '.')
            continue;
        if (e.is_directory(ec))
            m_folders.push_back(name);
        else if (e.path().extension() == ".json")
            m_files.push_back(name);
    }
    std::sort(m_folders.begin(), m_folders.end());
    std::sort(m_files.begin(), m_files.end());
}

std::optional<std::string> FileBrowser::draw(EditorApp& app) {
    if (!m_open)
        return std::nullopt;
    const char* title = m_mode == Mode::Open ? "Open level" : "Save level as";
    if (m_justOpened)
        ImGui::OpenPopup(title);
    std::optional<std::string> chosen;
    ImGui::SetNextWindowSize(ImVec2(560, 420), ImGuiCond_Appearing);
    ImGui::SetNextWindowPos(
        ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.5f),
        ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
    if (ImGui::BeginPopupModal(title, &m_open)) {
        ImGui::TextUnformatted(m_folder.c_str());
        if (ImGui::Button("Up")) {
            m_folder = fs::path(m_folder).parent_path().string();
            list();
        }
        ImGui::BeginChild("files", ImVec2(0, -60), true);
        for (const std::string& f : m_folders)
            if (ImGui::Selectable((f + "/").c_str())) {
                m_folder = (fs::path(m_folder) / f).string();
                list();
                break;
            }
        for (const std::string& f : m_files) {
            if (ImGui::Selectable(f.c_str(), std::strcmp(m_name, f.c_str()) == 0,
                                  ImGuiSelectableFlags_AllowDoubleClick)) {
                std::snprintf(m_name, sizeof m_name, "%s", f.c_str());
                if (ImGui::IsMouseDoubleClicked(0))
                    chosen = (fs::path(m_folder) / f).string();
            }
        }
        ImGui::EndChild();
        if (m_justOpened)
            ImGui::SetKeyboardFocusHere();
        const bool enter =
            ImGui::InputText("File", m_name, sizeof m_name, ImGuiInputTextFlags_EnterReturnsTrue);
        app.markItem("browser_name");
        ImGui::SameLine();
        const bool ok = ImGui::Button(m_mode == Mode::Open ? "Open" : "Save");
        app.markItem("browser_ok");
        ImGui::SameLine();
        if (ImGui::Button("Cancel"))
            m_open = false;
        const bool accept = enter || ok || m_acceptRequested;
        m_acceptRequested = false;
        if (accept && m_name[0]) {
            // An absolute path or one relative to the folder shown.
            fs::path p(m_name);
            if (p.is_relative())
                p = fs::path(m_folder) / p;
            if (m_mode == Mode::Save && p.extension().empty())
                p += ".json";
            chosen = p.string();
        }
        if (chosen)
            m_open = false;
        if (!m_open)
            ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
    }
    m_justOpened = false;
    return chosen;
}

} // namespace mrt::editor
