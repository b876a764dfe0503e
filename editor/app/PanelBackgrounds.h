#pragma once

#include <imgui.h>
#include <vulkan/vulkan.h>

#include <deque>
#include <utility>
#include <vector>

namespace mrt::editor {

/// Opaque panel backgrounds filled with vkCmdClearAttachments instead of ImGui's triangles.
///
/// On lavapipe every pixel ImGui draws runs its textured, blended shader on the CPU, and the
/// panels' solid backgrounds are most of those pixels (about 40 % of a 1280x720 frame in the
/// default layout, 2 to 3 ms a frame). A clear is a fill of the rectangle. Each clear sits in
/// its window's draw list where ImGui would have drawn the fill, so windows drawn over one
/// another keep their order: a window's background is cleared first in its list (before its
/// title bar, borders and content), a rectangle added mid-list is cleared at that point.
/// Where nothing drawn earlier overlaps them (panels side by side, the usual layout), the
/// clears are gathered into one call before all of ImGui.
class PanelBackgrounds {
public:
    /// Forget last frame's clears (call before the UI is built).
    void reset();
    /// Inside Begin() of a window opened with ImGuiWindowFlags_NoBackground: clear its
    /// background (the window below its title bar) with the style's WindowBg colour.
    void windowBackground(bool hasTitleBar);
    /// Fill [lo, hi) (screen coordinates, clipped to the current clip rectangle) with an
    /// opaque colour at this point of the current window's draw list, as AddRectFilled would.
    /// Only for the first thing the window draws there (after its background): render() may
    /// move it before the window's other content.
    void fill(ImVec2 lo, ImVec2 hi, ImU32 colour);
    /// After ImGui::Render(): record `data` into `cmd` (inside the render pass whose
    /// attachment 0 is the swapchain colour image) with the clears in place.
    void render(ImDrawData* data, VkCommandBuffer cmd);

    /// What render() records before ImGui's own commands: per colour, the framebuffer
    /// rectangles cleared up front. The clears not among them were put into their draw lists.
    using Upfront = std::vector<std::pair<ImVec4, std::vector<VkRect2D>>>;
    /// render()'s first half, recording nothing (the tests look at it).
    Upfront plan(ImDrawData* data);

    struct Clear {
        ImDrawList* list = nullptr;
        bool first = false;   ///< at the front of `list` (a window background)
        ImVec4 rect;          ///< screen coordinates: x0, y0, x1, y1
        ImVec4 colour;        ///< 0..1, written as is to the UNORM attachment
        VkRect2D pixels{};    ///< set in render(): framebuffer pixels
        bool hoisted = false; ///< set in render(): cleared before all of ImGui
    };

private:
    std::deque<Clear> m_clears; // stable addresses: the callbacks hold pointers
};

} // namespace mrt::editor
