#include "ObjectsPanel.h"

#include "EditorApp.h"

#include <imgui.h>

#include <string>

namespace mrt::editor {

void ObjectsPanel::draw(EditorApp& app) {
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(display.x - 8 - 300, 286), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(300, 120), ImGuiCond_FirstUseEver);
    if (!app.beginPanel("Objects")) {
        ImGui::End();
        return;
    }
    const Level& level = app.level();
    if (ImGui::Button("Add sphere")) {
        Object o;
        const auto c = app.selectedCell();
        const double s = level.cellSize;
        o.position =
            c ? Vec3{(c->x + 0.5) * s, 1.0, (c->z + 0.5) * s} : Vec3{0.5 * s, 1.0, 0.5 * s};
        if (app.apply(AddObject{o}))
            app.selectObject(static_cast<int>(app.level().objects.size()) - 1);
    }
    for (int i = 0; i < static_cast<int>(level.objects.size()); ++i) {
        ImGui::PushID(i);
        Object o = level.objects[i];
        if (ImGui::Selectable(("sphere " + std::to_string(i)).c_str(), i == app.selectedObject()))
            app.selectObject(i);
        float pos[3] = {float(o.position.x), float(o.position.y), float(o.position.z)};
        bool changed = ImGui::DragFloat3("position", pos, 0.05f);
        if (ImGui::IsItemActivated())
            app.beginGroup("Move object");
        if (changed)
            app.apply(MoveObject{i, Vec3{pos[0], pos[1], pos[2]}});
        if (ImGui::IsItemDeactivated())
            app.endGroup();
        float radius = float(o.radius);
        changed = ImGui::DragFloat("radius", &radius, 0.01f, 0.05f, 2.0f);
        if (ImGui::IsItemActivated())
            app.beginGroup("Edit object");
        if (changed) {
            o.radius = radius;
            app.apply(EditObject{i, o});
        }
        if (ImGui::IsItemDeactivated())
            app.endGroup();
        if (ImGui::SmallButton("remove")) {
            app.apply(RemoveObject{i});
            ImGui::PopID();
            break;
        }
        ImGui::PopID();
    }
    ImGui::End();
}

} // namespace mrt::editor
