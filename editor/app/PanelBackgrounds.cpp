#include "PanelBackgrounds.h"

#include <backends/imgui_impl_vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace mrt::editor {

namespace {

// The command buffer being recorded: ImGui's callbacks receive only the draw list and command.
thread_local VkCommandBuffer t_cmd = VK_NULL_HANDLE;

void clearRects(VkCommandBuffer cmd, ImVec4 colour, const std::vector<VkRect2D>& pixels) {
    std::vector<VkClearRect> rects;
    for (const VkRect2D& r : pixels)
        if (r.extent.width > 0 && r.extent.height > 0)
            rects.push_back({r, 0, 1});
    if (rects.empty())
        return;
    VkClearAttachment attachment{};
    attachment.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
    attachment.colorAttachment = 0;
    attachment.clearValue.color = {{colour.x, colour.y, colour.z, colour.w}};
    vkCmdClearAttachments(cmd, 1, &attachment, static_cast<std::uint32_t>(rects.size()),
                          rects.data());
}

bool overlaps(ImVec4 a, ImVec4 b) {
    return a.x < b.z && b.x < a.z && a.y < b.w && b.y < a.w;
}

void clearCallback(const ImDrawList*, const ImDrawCmd* cmd) {
    const auto* c = static_cast<const PanelBackgrounds::Clear*>(cmd->UserCallbackData);
    if (t_cmd != VK_NULL_HANDLE && !c->hoisted)
        clearRects(t_cmd, c->colour, {c->pixels});
}

ImVec4 intersect(ImVec4 a, ImVec4 b) {
    return {std::max(a.x, b.x), std::max(a.y, b.y), std::min(a.z, b.z), std::min(a.w, b.w)};
}

} // namespace

void PanelBackgrounds::reset() {
    m_clears.clear();
}

void PanelBackgrounds::windowBackground(bool hasTitleBar) {
    const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
    // ImGui's own fill: from below the title bar to the window's far corner (rounding 0).
    const float top = hasTitleBar ? ImGui::GetFrameHeight() : 0.0f;
    Clear c;
    c.list = ImGui::GetWindowDrawList();
    c.first = true;
    c.rect = {pos.x, pos.y + top, pos.x + size.x, pos.y + size.y};
    // Through the packed colour ImGui's vertices would carry, so the clear writes the same bytes.
    c.colour = ImGui::ColorConvertU32ToFloat4(ImGui::GetColorU32(ImGuiCol_WindowBg));
    m_clears.push_back(c);
    // ImGui draws no border for a window without background: draw the one it would have, at
    // the same point of the list (after the title bar, before the content).
    const float border = ImGui::GetStyle().WindowBorderSize;
    if (border > 0) {
        ImDrawList* list = ImGui::GetWindowDrawList();
        list->PushClipRect(pos, ImVec2(pos.x + size.x, pos.y + size.y), false);
        list->AddRect(pos, ImVec2(pos.x + size.x, pos.y + size.y),
                      ImGui::GetColorU32(ImGuiCol_Border), ImGui::GetStyle().WindowRounding, 0,
                      border);
        list->PopClipRect();
    }
}

void PanelBackgrounds::fill(ImVec2 lo, ImVec2 hi, ImU32 colour) {
    ImDrawList* list = ImGui::GetWindowDrawList();
    const ImVec2 clipLo = list->GetClipRectMin(), clipHi = list->GetClipRectMax();
    Clear c;
    c.list = list;
    c.rect = intersect({lo.x, lo.y, hi.x, hi.y}, {clipLo.x, clipLo.y, clipHi.x, clipHi.y});
    c.colour = ImGui::ColorConvertU32ToFloat4(colour);
    m_clears.push_back(c);
    // The clear stands in for the fill at this point of the list (ImGui starts a new
    // command after a callback, so what follows draws over it).
    list->AddCallback(&clearCallback, &m_clears.back());
}

void PanelBackgrounds::render(ImDrawData* data, VkCommandBuffer cmd) {
    for (const auto& [colour, pixels] : plan(data))
        clearRects(cmd, colour, pixels);
    t_cmd = cmd;
    ImGui_ImplVulkan_RenderDrawData(data, cmd);
    t_cmd = VK_NULL_HANDLE;
}

PanelBackgrounds::Upfront PanelBackgrounds::plan(ImDrawData* data) {
    const ImVec2 scale = data->FramebufferScale, origin = data->DisplayPos;
    const float w = data->DisplaySize.x * scale.x, h = data->DisplaySize.y * scale.y;
    for (Clear& c : m_clears) {
        // Window positions and sizes are whole pixels (ImGui floors them), so rounding only
        // guards against a fractional scale.
        const float x0 = std::clamp(std::round((c.rect.x - origin.x) * scale.x), 0.0f, w);
        const float y0 = std::clamp(std::round((c.rect.y - origin.y) * scale.y), 0.0f, h);
        const float x1 = std::clamp(std::round((c.rect.z - origin.x) * scale.x), 0.0f, w);
        const float y1 = std::clamp(std::round((c.rect.w - origin.y) * scale.y), 0.0f, h);
        c.pixels = {
            {int(x0), int(y0)},
            {std::uint32_t(std::max(0.0f, x1 - x0)), std::uint32_t(std::max(0.0f, y1 - y0))}};
    }
    // Each list's footprint: its vertices' bounds and its clears.
    std::vector<ImVec4> bounds(std::size_t(data->CmdListsCount),
                               ImVec4(1e30f, 1e30f, -1e30f, -1e30f));
    std::vector<int> listOf(m_clears.size(), -1);
    for (int l = 0; l < data->CmdListsCount; ++l) {
        ImVec4& b = bounds[std::size_t(l)];
        for (const ImDrawVert& v : data->CmdLists[l]->VtxBuffer)
            b = {std::min(b.x, v.pos.x), std::min(b.y, v.pos.y), std::max(b.z, v.pos.x),
                 std::max(b.w, v.pos.y)};
        for (std::size_t k = 0; k < m_clears.size(); ++k)
            if (m_clears[k].list == data->CmdLists[l]) {
                listOf[k] = l;
                const ImVec4 r = m_clears[k].rect;
                b = {std::min(b.x, r.x), std::min(b.y, r.y), std::max(b.z, r.z),
                     std::max(b.w, r.w)};
            }
    }
    // A clear nothing drawn before its list overlaps can run before all of ImGui, with the
    // others of its colour in one call: on lavapipe each clear inside a render pass first
    // finishes the rasterization queued so far, so fewer clears keep the CPU threads busy.
    Upfront upfront[2]; // window backgrounds, then fills
    std::vector<char> backgroundInOrder(std::size_t(data->CmdListsCount), 0);
    for (int pass = 0; pass < 2; ++pass) // backgrounds first: a fill follows its window's
        for (std::size_t k = 0; k < m_clears.size(); ++k) {
            Clear& c = m_clears[k];
            const int l = listOf[k];
            if (c.first != (pass == 0) || l < 0)
                continue; // l < 0: its window drew nothing, and ImGui left its list out
            bool alone = !c.first ? !backgroundInOrder[std::size_t(l)] : true;
            for (int j = 0; j < l && alone; ++j)
                alone = !overlaps(bounds[std::size_t(j)], c.rect);
            c.hoisted = alone;
            if (alone) {
                auto& group = upfront[pass];
                auto it = std::find_if(group.begin(), group.end(), [&](const auto& g) {
                    return g.first.x == c.colour.x && g.first.y == c.colour.y &&
                           g.first.z == c.colour.z && g.first.w == c.colour.w;
                });
                if (it == group.end())
                    it = group.insert(group.end(), {c.colour, {}});
                it->second.push_back(c.pixels);
            } else if (c.first) {
                // Before everything the window drew in Begin(): title bar, borders, scrollbars.
                backgroundInOrder[std::size_t(l)] = 1;
                ImDrawCmd front = c.list->CmdBuffer[0];
                front.ElemCount = 0;
                front.IdxOffset = 0;
                front.VtxOffset = 0;
                front.UserCallback = &clearCallback;
                front.UserCallbackData = &c;
                c.list->CmdBuffer.insert(c.list->CmdBuffer.begin(), front);
            }
        }
    Upfront all = std::move(upfront[0]);
    all.insert(all.end(), upfront[1].begin(), upfront[1].end());
    return all;
}

} // namespace mrt::editor
