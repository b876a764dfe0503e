#include "StatusBar.h"

#include "EditorApp.h"

#include <imgui.h>

#include <filesystem>

namespace mrt::editor {

void StatusBar::draw(EditorApp& app) {
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    const float h = ImGui::GetFrameHeight();
    ImGui::SetNextWindowPos(ImVec2(0, display.y - h), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(display.x, h), ImGuiCond_Always);
    const ImGuiWindowFlags flags =
        ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
        ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus;
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 2));
    if (app.beginPanel("##status", flags)) {
        const std::string name = app.filePath().empty()
                                     ? "untitled"
                                     : std::filesystem::path(app.filePath()).filename().string();
        const double giMs = app.lit().lighting ? app.lit().lighting->milliseconds : 0.0;
        ImGui::Text("%.0f fps | render %.1f ms | GI %.1f ms%s | %zu warnings | %s%s | %s",
                    app.fps(), app.renderMs(), giMs, app.relightBusy() ? " (relighting)" : "",
                    app.warnings().size(), name.c_str(), app.dirty() ? " *" : "",
                    app.status().c_str());
    }
    ImGui::End();
    ImGui::PopStyleVar();
}

} // namespace mrt::editor
