#include "MapPanel.h"

#include "EditorApp.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace mrt::editor {

void MapPanel::draw(EditorApp& app) {
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(8, display.y - 30 - 330), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(330, 330), ImGuiCond_FirstUseEver);
    if (!app.beginPanel("Map", ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse)) {
        ImGui::End();
        return;
    }
    const Level& level = app.level();
    const float s = float(level.cellSize);
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImVec2 avail = ImGui::GetContentRegionAvail();
    avail.x = std::max(avail.x, 50.0f);
    avail.y = std::max(avail.y, 50.0f);
    if (!m_centred) {
        // Cells 0..7 (or the level's extent) fill the view at first.
        int x1 = 8, z1 = 8;
        for (const Cell& c : level.cells)
            x1 = std::max(x1, c.x + 1), z1 = std::max(z1, c.z + 1);
        m_zoom = std::min(avail.x / (x1 * s + 2), avail.y / (z1 * s + 2));
        m_panX = m_panY = 1.0f;
        m_centred = true;
    }
    auto toScreen = [&](float wx, float wz) {
        return ImVec2(origin.x + (wx + m_panX) * m_zoom, origin.y + (wz + m_panY) * m_zoom);
    };
    auto toWorld = [&](ImVec2 p) {
        return std::pair<float, float>((p.x - origin.x) / m_zoom - m_panX,
                                       (p.y - origin.y) / m_zoom - m_panY);
    };
    ImGui::InvisibleButton("map", avail,
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonMiddle);
    const bool hovered = ImGui::IsItemHovered();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->PushClipRect(origin, ImVec2(origin.x + avail.x, origin.y + avail.y), true);
    app.backgrounds().fill(origin, ImVec2(origin.x + avail.x, origin.y + avail.y),
                           IM_COL32(24, 26, 30, 255));

    // Grid.
    const auto [wx0, wz0] = toWorld(origin);
    const auto [wx1, wz1] = toWorld(ImVec2(origin.x + avail.x, origin.y + avail.y));
    for (int x = int(std::floor(wx0 / s)); x <= int(std::ceil(wx1 / s)); ++x)
        dl->AddLine(toScreen(x * s, wz0), toScreen(x * s, wz1), IM_COL32(55, 58, 66, 255));
    for (int z = int(std::floor(wz0 / s)); z <= int(std::ceil(wz1 / s)); ++z)
        dl->AddLine(toScreen(wx0, z * s), toScreen(wx1, z * s), IM_COL32(55, 58, 66, 255));
    // Cells: floor tinted by albedo, walls as lines.
    const auto selected = app.selectedCell();
    for (int i = 0; i < static_cast<int>(level.cells.size()); ++i) {
        const Cell& c = level.cells[i];
        const ImVec2 lo = toScreen(c.x * s, c.z * s), hi = toScreen((c.x + 1) * s, (c.z + 1) * s);
        const Vec3 a = level.albedo(i, SurfaceGroup::Floor);
        dl->AddRectFilled(lo, hi, IM_COL32(int(a.x * 150), int(a.y * 150), int(a.z * 150), 255));
        const Vec3 w = level.albedo(i, SurfaceGroup::Wall);
        const ImU32 wall =
            IM_COL32(int(80 + w.x * 175), int(80 + w.y * 175), int(80 + w.z * 175), 255);
        const SideSet open = openSides(c.module, c.rotation);
        const float t = std::max(2.0f, m_zoom * 0.15f);
        if (!open.has(Side::North))
            dl->AddLine(lo, ImVec2(hi.x, lo.y), wall, t);
        if (!open.has(Side::South))
            dl->AddLine(ImVec2(lo.x, hi.y), hi, wall, t);
        if (!open.has(Side::West))
            dl->AddLine(lo, ImVec2(lo.x, hi.y), wall, t);
        if (!open.has(Side::East))
            dl->AddLine(ImVec2(hi.x, lo.y), hi, wall, t);
        if (selected && selected->x == c.x && selected->z == c.z)
            dl->AddRect(lo, hi, IM_COL32(255, 160, 30, 255), 0.0f, 0, 2.0f);
    }
    // Warnings: escaping sides in red, lights in walls marked.
    for (const LevelWarning& w : app.warnings()) {
        if (w.kind == WarningKind::LightEscapes && w.side) {
            const auto step = sideStep(*w.side);
            const float cx = (w.cellX + 0.5f + 0.5f * step[0]) * s,
                        cz = (w.cellZ + 0.5f + 0.5f * step[1]) * s;
            const float hx = step[0] == 0 ? 0.5f * s : 0.0f, hz = step[1] == 0 ? 0.5f * s : 0.0f;
            dl->AddLine(toScreen(cx - hx, cz - hz), toScreen(cx + hx, cz + hz),
                        IM_COL32(255, 60, 40, 255), 3.0f);
        }
    }
    // Objects.
    for (int i = 0; i < static_cast<int>(level.objects.size()); ++i) {
        const Object& o = level.objects[i];
        dl->AddCircle(toScreen(float(o.position.x), float(o.position.z)), float(o.radius) * m_zoom,
                      i == app.selectedObject() ? IM_COL32(255, 200, 40, 255)
                                                : IM_COL32(180, 180, 200, 255));
    }
    // Lights.
    int hoveredLight = -1;
    const ImVec2 mouse = ImGui::GetIO().MousePos;
    for (int i = 0; i < static_cast<int>(level.lights.size()); ++i) {
        const Light& l = level.lights[i];
        const ImVec2 p = toScreen(float(l.position.x), float(l.position.z));
        const double peak = std::max({l.intensity.x, l.intensity.y, l.intensity.z, 1e-9});
        const ImU32 col = IM_COL32(int(255 * l.intensity.x / peak), int(255 * l.intensity.y / peak),
                                   int(255 * l.intensity.z / peak), 255);
        dl->AddCircleFilled(p, 6.0f, col);
        dl->AddCircle(p, 8.0f,
                      i == app.selectedLight() ? IM_COL32(255, 220, 40, 255)
                                               : IM_COL32(20, 20, 20, 255),
                      0, 2.0f);
        if (l.type == LightType::Spot)
            dl->AddLine(p, ImVec2(p.x + float(l.direction.x) * 16, p.y + float(l.direction.z) * 16),
                        col, 2.0f);
        if (hovered && std::hypot(mouse.x - p.x, mouse.y - p.y) < 9.0f)
            hoveredLight = i;
        app.markPoint("map_light_" + std::to_string(i), p.x, p.y);
    }
    // Cell centres for the GUI test's UI map (cells 0..7 around the origin).
    for (int z = 0; z < 8; ++z)
        for (int x = 0; x < 8; ++x) {
            const ImVec2 p = toScreen((x + 0.5f) * s, (z + 0.5f) * s);
            app.markPoint("map_cell_" + std::to_string(x) + "_" + std::to_string(z), p.x, p.y);
        }
    dl->PopClipRect();

    // Interaction.
    const auto [mx, mz] = toWorld(mouse);
    const CellCoord cell{int(std::floor(mx / s)), int(std::floor(mz / s))};
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
        if (hoveredLight >= 0 && (app.tool() == Tool::Select || app.tool() == Tool::Place ||
                                  app.tool() == Tool::Paint)) {
            m_dragLight = hoveredLight;
            app.selectLight(hoveredLight);
            app.beginGroup("Move light");
        } else {
            m_stroke = true;
            app.beginStroke();
            app.useToolAt(cell, ImGui::GetIO().KeyShift);
        }
    }
    if (m_dragLight >= 0) {
        if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
            if (m_dragLight < static_cast<int>(level.lights.size())) {
                Vec3 p = level.lights[m_dragLight].position;
                p.x = mx;
                p.z = mz;
                if (p != level.lights[m_dragLight].position)
                    app.apply(MoveLight{m_dragLight, p});
            }
        } else {
            app.endGroup();
            m_dragLight = -1;
        }
    } else if (m_stroke) {
        if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
            if (app.tool() == Tool::Place || app.tool() == Tool::Erase || app.tool() == Tool::Paint)
                app.useToolAt(cell, ImGui::GetIO().KeyShift);
        } else {
            app.endStroke();
            m_stroke = false;
        }
    }
    // Pan with the middle button, zoom with the wheel (about the mouse).
    if (hovered && ImGui::IsMouseDragging(ImGuiMouseButton_Middle)) {
        const ImVec2 d = ImGui::GetIO().MouseDelta;
        m_panX += d.x / m_zoom;
        m_panY += d.y / m_zoom;
    }
    if (hovered && ImGui::GetIO().MouseWheel != 0) {
        const float f = std::pow(1.15f, ImGui::GetIO().MouseWheel);
        const float nz = std::clamp(m_zoom * f, 1.0f, 200.0f);
        m_panX = (mouse.x - origin.x) / nz - mx;
        m_panY = (mouse.y - origin.y) / nz - mz;
        m_zoom = nz;
    }
    if (hovered)
        ImGui::SetTooltip("cell %d, %d", cell.x, cell.z);
    ImGui::End();
}

} // namespace mrt::editor
