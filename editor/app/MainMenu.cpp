#include "MainMenu.h"

#include "EditorApp.h"

#include <imgui.h>

#include <string>

namespace mrt::editor {

void MainMenu::draw(EditorApp& app) {
    if (!ImGui::BeginMainMenuBar())
        return;
    app.coverWithWindow();
    if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("New", "Ctrl+N"))
            app.guardUnsaved([&app] { app.newLevel(); });
        if (ImGui::MenuItem("Open...", "Ctrl+O"))
            app.guardUnsaved([&app] { app.openDialog(); });
        if (ImGui::BeginMenu("Open recent", !app.recentFiles().empty())) {
            for (const std::string& path : app.recentFiles())
                if (ImGui::MenuItem(path.c_str())) {
                    const std::string p = path;
                    app.guardUnsaved([&app, p] { app.openPath(p); });
                }
            ImGui::EndMenu();
        }
        if (ImGui::MenuItem("Save", "Ctrl+S"))
            app.save();
        if (ImGui::MenuItem("Save as...", "Ctrl+Shift+S"))
            app.saveAsDialog();
        ImGui::Separator();
        if (ImGui::MenuItem("Quit", "Ctrl+Q"))
            app.quit();
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit")) {
        const std::string undo = "Undo " + app.levelEditor().undoName();
        const std::string redo = "Redo " + app.levelEditor().redoName();
        if (ImGui::MenuItem(undo.c_str(), "Ctrl+Z", false, app.levelEditor().canUndo()))
            app.undo();
        if (ImGui::MenuItem(redo.c_str(), "Ctrl+Shift+Z", false, app.levelEditor().canRedo()))
            app.redo();
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View")) {
        for (render::ViewMode m : render::kAllViewModes)
            if (ImGui::MenuItem(render::viewModeName(m), nullptr, app.viewMode() == m))
                app.setViewMode(m);
        ImGui::Separator();
        if (ImGui::MenuItem("Frame selection", "F"))
            app.frameSelection();
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Help")) {
        if (ImGui::MenuItem("Shortcuts", "F1"))
            app.showHelp(true);
        ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
}

} // namespace mrt::editor
