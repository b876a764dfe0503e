#include "HelpOverlay.h"

#include "EditorApp.h"

#include <imgui.h>

namespace mrt::editor {

namespace {

const char* kShortcuts[][2] = {
    {"Ctrl+N / Ctrl+O", "new level / open"},
    {"Ctrl+S / Ctrl+Shift+S", "save / save as"},
    {"Ctrl+Z", "undo"},
    {"Ctrl+Shift+Z, Ctrl+Y", "redo"},
    {"Ctrl+Q", "quit"},
    {"B / E / R / P / I / S", "place / erase / rotate / paint (auto-tile) / pick / select"},
    {"1 .. 5", "dead end, corridor, corner, tee, cross"},
    {"Z / Shift+Z", "rotate the module (or the selected cell) cw / ccw"},
    {"L / Shift+L", "add a point / spot light"},
    {"Delete", "remove the selected cell or light"},
    {"F", "frame the selection (else the level)"},
    {"Alt+left drag, right drag", "orbit"},
    {"middle drag", "pan"},
    {"wheel", "zoom"},
    {"right drag + W A S D / Q E", "fly"},
    {"left click / drag", "use the tool; drag a light gizmo to move it"},
    {"F1", "this help"},
};

} // namespace

void HelpOverlay::draw(EditorApp& app) {
    if (!app.helpShown())
        return;
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always,
                            ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowBgAlpha(0.92f);
    bool open = true;
    if (ImGui::Begin("Help (F1)", &open,
                     ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse)) {
        if (ImGui::BeginTable("keys", 2)) {
            for (const auto& row : kShortcuts) {
                ImGui::TableNextRow();
                ImGui::TableNextColumn();
                ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.4f, 1.0f), "%s", row[0]);
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(row[1]);
            }
            ImGui::EndTable();
        }
    }
    ImGui::End();
    if (!open)
        app.showHelp(false);
}

} // namespace mrt::editor
