// PanelBackgrounds: which panel backgrounds become clears before all of ImGui, and which stay
// in their draw lists because a window drawn earlier overlaps them. ImGui runs headless here
// (a display size and a built font atlas are all it needs to lay windows out).
#include "PanelBackgrounds.h"

#include <gtest/gtest.h>

#include <functional>

namespace mrt::editor {
namespace {

class PanelBackgroundsTest : public ::testing::Test {
protected:
    void SetUp() override {
        ImGui::CreateContext();
        ImGuiIO& io = ImGui::GetIO();
        io.IniFilename = nullptr;
        io.DisplaySize = ImVec2(800, 600);
        io.DeltaTime = 1.0f / 60.0f;
        unsigned char* pixels = nullptr;
        int w = 0, h = 0;
        io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
        ImGui::StyleColorsDark();
    }
    void TearDown() override { ImGui::DestroyContext(); }

    /// One frame: `build` opens the windows; returns the plan of its draw data.
    PanelBackgrounds::Upfront frame(const std::function<void()>& build) {
        ImGui::NewFrame();
        backgrounds.reset();
        build();
        ImGui::Render();
        return backgrounds.plan(ImGui::GetDrawData());
    }
    /// A panel as the editor opens one (EditorApp::beginPanel), with a line of text.
    void panel(const char* name, ImVec2 pos, ImVec2 size) {
        ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
        ImGui::SetNextWindowSize(size, ImGuiCond_Always);
        if (ImGui::Begin(name, nullptr, ImGuiWindowFlags_NoBackground)) {
            backgrounds.windowBackground(true);
            ImGui::Text("%s", name);
        }
        ImGui::End();
    }
    /// Draw-list commands that are our clear callbacks.
    static int callbacks(const ImDrawData* data) {
        int n = 0;
        for (int l = 0; l < data->CmdListsCount; ++l)
            for (const ImDrawCmd& c : data->CmdLists[l]->CmdBuffer)
                n += c.UserCallback != nullptr && c.UserCallback != ImDrawCallback_ResetRenderState;
        return n;
    }

    PanelBackgrounds backgrounds;
};

TEST_F(PanelBackgroundsTest, SideBySidePanelsAreClearedInOneCallBeforeImGui) {
    const auto build = [&] {
        panel("A", ImVec2(10, 20), ImVec2(200, 300));
        panel("B", ImVec2(300, 20), ImVec2(150, 100));
    };
    frame(build); // the first frame only sizes windows
    const auto plan = frame(build);
    ASSERT_EQ(plan.size(), 1u); // one colour: WindowBg
    const ImVec4 bg = ImGui::ColorConvertU32ToFloat4(ImGui::GetColorU32(ImGuiCol_WindowBg));
    EXPECT_EQ(plan[0].first.x, bg.x);
    EXPECT_EQ(plan[0].first.w, bg.w);
    ASSERT_EQ(plan[0].second.size(), 2u);
    // ImGui's own background: the window below its title bar, in whole pixels.
    const float title = ImGui::GetFrameHeight();
    const VkRect2D a = plan[0].second[0];
    EXPECT_EQ(a.offset.x, 10);
    EXPECT_EQ(a.offset.y, 20 + int(title));
    EXPECT_EQ(a.extent.width, 200u);
    EXPECT_EQ(a.extent.height, 300u - std::uint32_t(title));
    EXPECT_EQ(plan[0].second[1].offset.x, 300);
    EXPECT_EQ(callbacks(ImGui::GetDrawData()), 0);
}

TEST_F(PanelBackgroundsTest, APanelOverAnotherIsClearedInItsOwnDrawList) {
    // B overlaps A and is drawn after it (on top): A's clear may go first, B's must wait for
    // A's content, or A's text would show through B.
    const auto build = [&] {
        panel("A", ImVec2(10, 20), ImVec2(200, 300));
        panel("B", ImVec2(100, 100), ImVec2(200, 100));
    };
    frame(build);
    const auto plan = frame(build);
    ASSERT_EQ(plan.size(), 1u);
    ASSERT_EQ(plan[0].second.size(), 1u);
    EXPECT_EQ(plan[0].second[0].offset.x, 10);
    const ImDrawData* data = ImGui::GetDrawData();
    ASSERT_EQ(callbacks(data), 1);
    // The callback is the first command of B's list: before its title bar and border.
    bool found = false;
    for (int l = 0; l < data->CmdListsCount; ++l) {
        const ImDrawCmd& first = data->CmdLists[l]->CmdBuffer[0];
        if (first.UserCallback) {
            found = true;
            EXPECT_EQ(first.ElemCount, 0u);
            const auto* c = static_cast<const PanelBackgrounds::Clear*>(first.UserCallbackData);
            EXPECT_EQ(c->pixels.offset.x, 100);
            EXPECT_FALSE(c->hoisted);
        }
    }
    EXPECT_TRUE(found);
}

TEST_F(PanelBackgroundsTest, AFillFollowsItsWindowsBackgroundIntoTheList) {
    const ImU32 map = IM_COL32(24, 26, 30, 255);
    const auto build = [&](ImVec2 bPos) {
        panel("A", ImVec2(10, 20), ImVec2(200, 300));
        ImGui::SetNextWindowPos(bPos, ImGuiCond_Always);
        ImGui::SetNextWindowSize(ImVec2(200, 200), ImGuiCond_Always);
        if (ImGui::Begin("B", nullptr, ImGuiWindowFlags_NoBackground)) {
            backgrounds.windowBackground(true);
            const ImVec2 o = ImGui::GetCursorScreenPos();
            backgrounds.fill(o, ImVec2(o.x + 50, o.y + 40), map);
        }
        ImGui::End();
    };
    // Apart: both backgrounds and the fill are cleared up front, the fill after them.
    frame([&] { build(ImVec2(400, 20)); });
    auto plan = frame([&] { build(ImVec2(400, 20)); });
    ASSERT_EQ(plan.size(), 2u);
    EXPECT_EQ(plan[0].second.size(), 2u);
    EXPECT_EQ(plan[1].second.size(), 1u);
    EXPECT_EQ(plan[1].second[0].extent.width, 50u);
    EXPECT_EQ(plan[1].second[0].extent.height, 40u);
    EXPECT_EQ(plan[1].first.x, ImGui::ColorConvertU32ToFloat4(map).x);
    // Over A: B's background waits in its list, and so must the fill, which lies inside it.
    plan = frame([&] { build(ImVec2(50, 50)); });
    ASSERT_EQ(plan.size(), 1u);
    EXPECT_EQ(plan[0].second.size(), 1u);
    EXPECT_EQ(callbacks(ImGui::GetDrawData()), 2);
}

} // namespace
} // namespace mrt::editor
