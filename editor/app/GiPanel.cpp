#include "GiPanel.h"

#include "EditorApp.h"

#include <imgui.h>

#include <cmath>
#include <string>

namespace mrt::editor {

namespace {

/// Write one key of the level's settings (undoable), only when it changed.
void setSetting(EditorApp& app, const char* key, const Json& value) {
    const Json& settings = app.level().settings;
    if (settings.contains(key) && settings[key] == value)
        return;
    app.apply(SetSetting{key, value});
}

} // namespace

void GiPanel::draw(EditorApp& app) {
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(display.x - 8 - 300, 414), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(300, display.y - 414 - 30), ImGuiCond_FirstUseEver);
    if (!app.beginPanel("GI")) {
        ImGui::End();
        return;
    }
    const RelightSettings s = app.relightSettings();
    int method = int(s.method);
    if (ImGui::Combo("method", &method, "reference\0mrt\0"))
        setSetting(app, "method", method == 0 ? "reference" : "mrt");
    int k = s.k;
    if (ImGui::SliderInt("k", &k, 1, 64))
        setSetting(app, "k", k);
    int depth = s.depth;
    if (ImGui::SliderInt("depth", &depth, 0, 4))
        setSetting(app, "depth", depth);
    bool carry = s.carry;
    if (ImGui::Checkbox("carry light past depth", &carry))
        setSetting(app, "carry", carry);
    int basis = s.basis == "direct" ? 1 : (s.basis == "indirect" ? 2 : 0);
    if (ImGui::Combo("basis", &basis, "hybrid\0direct\0indirect\0"))
        setSetting(app, "basis", basis == 1 ? "direct" : (basis == 2 ? "indirect" : "hybrid"));
    // Light probes (dynamic objects): their cell's reflected direct light from every vertex,
    // or through the basis (2-4x faster, less accurate: README, Light probes).
    int probeDirect = s.probeDirect == "basis" ? 1 : 0;
    if (ImGui::Combo("probe direct", &probeDirect, "exact\0basis\0"))
        setSetting(app, "probe_direct", probeDirect == 1 ? "basis" : "exact");
    // The per-vertex products in float, or in bfloat16 (the reconstruction about 2x faster,
    // the projection 1.2-1.4x; together they move the answer by their rounding, 0.2 % on
    // maze8: README, Vertex products in bfloat16).
    auto precisionCombo = [&](const char* key, const std::string& value) {
        int bf16 = value == "bf16" ? 1 : 0;
        if (ImGui::Combo(key, &bf16, "fp32\0bf16\0"))
            setSetting(app, key, bf16 == 1 ? "bf16" : "fp32");
    };
    precisionCombo("reconstruct", s.reconstruct);
    precisionCombo("project", s.project);
    float logTol = float(std::log10(s.tolerance));
    if (ImGui::SliderFloat("log10 tolerance", &logTol, -8.0f, -1.0f, "%.1f"))
        setSetting(app, "tolerance", std::pow(10.0, double(logTol)));
    float logBounce = float(std::log10(s.bounceTolerance));
    if (ImGui::SliderFloat("log10 bounce tol.", &logBounce, -6.0f, -1.0f, "%.1f"))
        setSetting(app, "bounce_tolerance", std::pow(10.0, double(logBounce)));
    // After an edit: update only the cells it reaches (exact to the update tolerance), or run
    // the bounce loop over the whole level.
    bool local = s.localUpdate;
    if (ImGui::Checkbox("update only what an edit reaches", &local))
        setSetting(app, "local_update", local);
    int resolution = s.resolution > 0 ? s.resolution : kDefaultResolution;
    if (ImGui::SliderInt("resolution", &resolution, 2, 16))
        setSetting(app, "resolution", resolution);
    // The combo lists every view mode by its CLI name, in enum order (value = index).
    static const std::string viewItems = [] {
        std::string items;
        for (render::ViewMode m : render::kAllViewModes)
            items += std::string(render::viewModeName(m)) + '\0';
        return items;
    }();
    int view = int(app.viewMode());
    if (ImGui::Combo("view", &view, viewItems.c_str()))
        app.setViewMode(static_cast<render::ViewMode>(view));
    ImGui::SliderFloat("exposure", &app.exposure(), 0.05f, 8.0f, "%.2f",
                       ImGuiSliderFlags_Logarithmic);
    ImGui::Checkbox("grid", &app.showGrid());
    ImGui::Separator();
    const auto& lit = app.lit();
    if (lit.lighting) {
        ImGui::Text("last relight %.1f ms (%s)%s", lit.lighting->milliseconds,
                    lit.lighting->method == RelightMethod::Mrt ? "mrt" : "reference",
                    app.relightBusy() ? ", relighting..." : "");
        std::string stages;
        for (auto it = lit.lighting->stages.begin(); it != lit.lighting->stages.end(); ++it) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%s %.1f  ", it.key().c_str(), it.value().get<double>());
            stages += buf;
        }
        ImGui::TextWrapped("stages ms: %s", stages.c_str());
        if (lit.lighting->method == RelightMethod::Mrt)
            ImGui::Text("k used %d, depth %d, bounce iterations %d", lit.lighting->k,
                        lit.lighting->depth, lit.lighting->iterations);
    } else {
        ImGui::TextDisabled(app.relightBusy() ? "relighting..." : "no lighting yet");
    }
    if (!app.relightError().empty())
        ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", app.relightError().c_str());
    if (lit.lighting && !lit.lighting->plan.empty()) {
        if (ImGui::TreeNode("simulation plan")) {
            for (auto it = lit.lighting->plan.begin(); it != lit.lighting->plan.end(); ++it)
                ImGui::TextWrapped("%s: %s", it.key().c_str(),
                                   it.value().is_string() ? it.value().get<std::string>().c_str()
                                                          : it.value().dump().c_str());
            ImGui::TreePop();
        }
    } else {
        ImGui::TextDisabled("simulation plan: none reported");
    }
    ImGui::End();
}

} // namespace mrt::editor
