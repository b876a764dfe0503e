#include "PalettePanel.h"

#include "EditorApp.h"

#include <imgui.h>

#include <string>

namespace mrt::editor {

namespace {

/// Draw a module seen from above: floor square, walls as thick lines on closed sides.
void modulePreview(ImDrawList* dl, ImVec2 p, float size, ModuleType type, int rotation,
                   bool selected) {
    dl->AddRectFilled(p, ImVec2(p.x + size, p.y + size),
                      selected ? IM_COL32(150, 110, 40, 255) : IM_COL32(50, 52, 60, 255));
    const ImVec2 lo(p.x + 4, p.y + 4), hi(p.x + size - 4, p.y + size - 4);
    dl->AddRectFilled(lo, hi, IM_COL32(95, 98, 108, 255));
    const SideSet open = openSides(type, rotation);
    const ImU32 wall = IM_COL32(230, 230, 235, 255);
    const float t = 3.0f;
    if (!open.has(Side::North))
        dl->AddLine(lo, ImVec2(hi.x, lo.y), wall, t);
    if (!open.has(Side::South))
        dl->AddLine(ImVec2(lo.x, hi.y), hi, wall, t);
    if (!open.has(Side::West))
        dl->AddLine(lo, ImVec2(lo.x, hi.y), wall, t);
    if (!open.has(Side::East))
        dl->AddLine(ImVec2(hi.x, lo.y), hi, wall, t);
}

const char* kToolNames[] = {"Place (B)", "Erase (E)", "Rotate (R)",
                            "Paint (P)", "Pick (I)",  "Select (S)"};

} // namespace

void PalettePanel::draw(EditorApp& app) {
    ImGui::SetNextWindowPos(ImVec2(8, 28), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(236, 300), ImGuiCond_FirstUseEver);
    if (!app.beginPanel("Palette")) {
        ImGui::End();
        return;
    }
    const float size = 38.0f;
    for (int i = 0; i < kModuleTypeCount; ++i) {
        const ModuleType type = kAllModuleTypes[i];
        ImGui::PushID(i);
        const ImVec2 p = ImGui::GetCursorScreenPos();
        if (ImGui::InvisibleButton("module", ImVec2(size, size)))
            app.setPaletteModule(type);
        app.markItem(std::string("palette_") + moduleTypeName(type));
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("%s (%d)", moduleTypeName(type), i + 1);
        modulePreview(ImGui::GetWindowDrawList(), p, size, type, app.paletteRotation(),
                      type == app.paletteModule());
        ImGui::PopID();
        if (i + 1 < kModuleTypeCount)
            ImGui::SameLine();
    }
    ImGui::Text("%s, rotation %d", moduleTypeName(app.paletteModule()), app.paletteRotation());
    if (ImGui::Button("Rotate ccw (Shift+Z)"))
        app.rotatePalette(false);
    ImGui::SameLine();
    if (ImGui::Button("cw (Z)"))
        app.rotatePalette(true);
    ImGui::Separator();
    for (int t = 0; t < 6; ++t) {
        if (ImGui::RadioButton(kToolNames[t], int(app.tool()) == t))
            app.setTool(static_cast<Tool>(t));
        app.markItem(std::string("tool_") + std::to_string(t));
        if (t % 2 == 0)
            ImGui::SameLine(118);
    }
    ImGui::End();
}

} // namespace mrt::editor
