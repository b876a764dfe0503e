#include "LightsPanel.h"

#include "EditorApp.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace mrt::editor {

namespace {

/// Apply an edit of light `index` from a widget; a drag of the widget is one undo step.
void editLight(EditorApp& app, int index, const Light& light, bool changed) {
    if (ImGui::IsItemActivated())
        app.beginGroup("Edit light");
    if (changed)
        app.apply(EditLight{index, light});
    if (ImGui::IsItemDeactivated())
        app.endGroup();
}

} // namespace

void LightsPanel::draw(EditorApp& app) {
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(display.x - 8 - 300, 28), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(300, 250), ImGuiCond_FirstUseEver);
    if (!app.beginPanel("Lights")) {
        ImGui::End();
        return;
    }
    if (ImGui::Button("Add point light"))
        app.addLight(LightType::Point);
    app.markItem("add_point_light");
    ImGui::SameLine();
    if (ImGui::Button("Add spot light"))
        app.addLight(LightType::Spot);
    app.markItem("add_spot_light");
    const Level& level = app.level();
    ImGui::BeginChild("list", ImVec2(0, 70), true);
    for (int i = 0; i < static_cast<int>(level.lights.size()); ++i) {
        const Light& l = level.lights[i];
        const std::string label = std::to_string(i) + ": " +
                                  (l.type == LightType::Spot ? "spot" : "point") + " (" +
                                  std::to_string(int(std::round(l.position.x))) + ", " +
                                  std::to_string(int(std::round(l.position.z))) + ")";
        if (ImGui::Selectable(label.c_str(), i == app.selectedLight()))
            app.selectLight(i);
    }
    ImGui::EndChild();
    const int i = app.selectedLight();
    if (i >= 0 && i < static_cast<int>(level.lights.size())) {
        Light l = level.lights[i];
        int type = int(l.type);
        bool changed = ImGui::Combo("type", &type, "point\0spot\0");
        l.type = static_cast<LightType>(type);
        editLight(app, i, l, changed);
        float pos[3] = {float(l.position.x), float(l.position.y), float(l.position.z)};
        changed = ImGui::DragFloat3("position", pos, 0.05f);
        l.position = {pos[0], pos[1], pos[2]};
        editLight(app, i, l, changed);
        // Colour (normalized) and intensity (the largest channel, W/sr) edited apart.
        const double peak = std::max({l.intensity.x, l.intensity.y, l.intensity.z, 1e-9});
        float colour[3] = {float(l.intensity.x / peak), float(l.intensity.y / peak),
                           float(l.intensity.z / peak)};
        float intensity = float(peak);
        changed = ImGui::ColorEdit3("colour", colour);
        if (changed)
            l.intensity = Vec3{colour[0], colour[1], colour[2]} * double(intensity);
        editLight(app, i, l, changed);
        changed = ImGui::DragFloat("intensity W/sr", &intensity, 0.2f, 0.0f, 10000.0f);
        if (changed)
            l.intensity = Vec3{colour[0], colour[1], colour[2]} * double(std::max(intensity, 0.0f));
        editLight(app, i, l, changed);
        if (l.type == LightType::Spot) {
            float dir[3] = {float(l.direction.x), float(l.direction.y), float(l.direction.z)};
            changed = ImGui::DragFloat3("direction", dir, 0.02f, -1.0f, 1.0f);
            if (changed && (dir[0] != 0 || dir[1] != 0 || dir[2] != 0))
                l.direction = normalize(Vec3{dir[0], dir[1], dir[2]});
            editLight(app, i, l, changed);
            float inner = float(l.innerAngle), outer = float(l.outerAngle);
            changed = ImGui::SliderFloat("inner angle", &inner, 0.0f, 89.0f);
            l.innerAngle = std::min(inner, outer);
            editLight(app, i, l, changed);
            changed = ImGui::SliderFloat("outer angle", &outer, 0.5f, 89.5f);
            l.outerAngle = std::max(outer, float(l.innerAngle));
            editLight(app, i, l, changed);
        }
        if (ImGui::Button("Remove light (Delete)"))
            app.apply(RemoveLight{i}), app.selectLight(-1);
    } else {
        ImGui::TextDisabled("Select a light (click it in the map or 3D view).");
    }
    ImGui::End();
}

} // namespace mrt::editor
