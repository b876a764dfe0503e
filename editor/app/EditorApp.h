#pragma once

#include "Camera.h"
#include "FileBrowser.h"
#include "LitLevel.h"
#include "PanelBackgrounds.h"
#include "RelightWorker.h"
#include "RenderScene.h"
#include "ViewMode.h"

#include "mrt/level/LevelEditor.h"
#include "mrt/level/LevelWarnings.h"
#include "mrt/runtime/Relighter.h"

#include <vulkan/vulkan.h>

#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

struct GLFWwindow;
struct ImVec2;

namespace mrt::render {
class Renderer;
class SwapchainTarget;
class VulkanContext;
} // namespace mrt::render

namespace mrt::editor {

/// The editing tools (Tiled / Blender names and keys).
enum class Tool { Place, Erase, Rotate, Paint, Pick, Select };

/// Command-line options of mrt-editor.
struct EditorOptions {
    std::string level; ///< empty: a new, empty level
    int width = 1280, height = 720;
    int benchFrames = 0;   ///< > 0: benchmark mode
    bool benchSync = true; ///< relight inside each benchmark frame (else on the worker)
    bool validation = false;
    int shadowMapSize = 512;                        ///< texels per cube shadow face edge
    render::ViewMode view = render::ViewMode::Full; ///< the view mode to start in
    std::string uiMapPath;        ///< write widget positions here each frame (GUI tests)
    double autosaveSeconds = 120; ///< an edited level is autosaved this often
    /// Solver worker threads; 0: all cores, or half of them when the renderer rasterizes on
    /// the CPU (lavapipe), where both threads fought lavapipe's own for 2 cores.
    int solverThreads = 0;
};

/// The mrt-editor application: window, renderer, ImGui panels, tools, files, live relight.
/// Everything that changes the level goes through LevelEditor commands.
class EditorApp {
public:
    explicit EditorApp(EditorOptions options);
    ~EditorApp();
    EditorApp(const EditorApp&) = delete;
    EditorApp& operator=(const EditorApp&) = delete;

    /// Open the window and run until the user quits; the process exit code.
    int run();

    // --- What panels read and do -------------------------------------------------------
    const Level& level() const { return m_editor.level(); }
    LevelEditor& levelEditor() { return m_editor; }
    /// Apply a command; a refusal shows in the status bar.
    bool apply(const Command& command);
    void beginGroup(const std::string& name) { m_editor.beginGroup(name); }
    void endGroup() { m_editor.endGroup(); }
    void undo();
    void redo();

    Tool tool() const { return m_tool; }
    void setTool(Tool t) { m_tool = t; }
    ModuleType paletteModule() const { return m_paletteModule; }
    void setPaletteModule(ModuleType t) { m_paletteModule = t; }
    int paletteRotation() const { return m_paletteRotation; }
    void rotatePalette(bool clockwise);

    std::optional<CellCoord> selectedCell() const { return m_selectedCell; }
    void selectCell(std::optional<CellCoord> c) {
        m_selectedCell = c;
        if (c)
            m_selectedLight = -1;
    }
    int selectedLight() const { return m_selectedLight; }
    void selectLight(int i) {
        m_selectedLight = i;
        if (i >= 0)
            m_selectedCell.reset();
    }
    int selectedObject() const { return m_selectedObject; }
    void selectObject(int i) { m_selectedObject = i; }

    /// Apply the current tool at a grid cell (a click, or a drag entering the cell).
    void useToolAt(CellCoord cell, bool shift);
    /// Start / end a stroke: everything applied between is one undo step.
    void beginStroke();
    void endStroke();
    /// Add a point or spot light in the selected cell (else the level's centre), select it.
    void addLight(LightType type);
    void deleteSelection();

    render::ViewMode viewMode() const { return m_view; }
    void setViewMode(render::ViewMode v) { m_view = v; }
    float& exposure() { return m_exposure; }
    bool& showGrid() { return m_showGrid; }
    render::Camera& camera() { return m_camera; }
    void frameSelection();

    /// Relight settings the level's settings ask for (defaults where they say nothing).
    RelightSettings relightSettings() const;
    const render::LitLevel& lit() const { return m_lit; }
    bool relightBusy() const { return m_worker.busy(); }
    std::string relightError() const { return m_worker.lastError(); }
    const std::vector<LevelWarning>& warnings() const { return m_warnings; }
    double fps() const { return m_fps; }
    double renderMs() const { return m_renderMs; }

    // Files.
    const std::string& filePath() const { return m_path; }
    bool dirty() const { return m_editor.dirty() || m_recoveredUnsaved; }
    const std::vector<std::string>& recentFiles() const { return m_recent; }
    /// Run `action` now, or after asking to save when there are unsaved changes.
    void guardUnsaved(std::function<void()> action);
    void newLevel();
    void openDialog();
    bool openPath(const std::string& path);
    void save();
    void saveAsDialog();
    bool savePath(const std::string& path);
    void quit();
    void showHelp(bool on) { m_help = on; }
    bool helpShown() const { return m_help; }
    void setStatus(const std::string& message);
    const std::string& status() const { return m_status; }

    /// Record the last ImGui item's centre under `name` for the GUI test's UI map.
    void markItem(const std::string& name);
    /// Record a point (screen pixels) under `name` for the UI map.
    void markPoint(const std::string& name, float x, float y);
    /// The current ImGui window (between Begin and End) is opaque: the renderer does not
    /// shade the level under it this frame.
    void coverWithWindow();
    /// ImGui::Begin for an opaque panel: its background is a clear (PanelBackgrounds) and
    /// the 3D view is not shaded under it (coverWithWindow). False when collapsed; call
    /// ImGui::End() either way.
    bool beginPanel(const char* name, ImGuiWindowFlags flags = 0);
    PanelBackgrounds& backgrounds() { return m_backgrounds; }

private:
    int runBenchmark();
    int runOffscreenBenchmark();
    void frame();
    void handleShortcuts();
    void handleViewportMouse();
    void drawUi();
    void drawUnsavedPrompt();
    void drawRecoveryPrompt();
    void pollRelight(bool force);
    void autosave();
    void loadRecent();
    void addRecent(const std::string& path);
    void writeUiMap();
    std::optional<CellCoord> cellUnderMouse(float x, float y) const;
    render::RenderScene scene() const;

    EditorOptions m_options;
    GLFWwindow* m_window = nullptr;
    std::unique_ptr<render::VulkanContext> m_context;
    std::unique_ptr<render::SwapchainTarget> m_target;
    std::unique_ptr<render::Renderer> m_renderer;
    VkDescriptorPool m_imguiPool = VK_NULL_HANDLE;

    LevelEditor m_editor;
    RelightWorker m_worker;
    render::LitLevel m_lit;
    std::uint64_t m_submittedEdit = ~0ull;
    RelightSettings m_submittedSettings;
    bool m_submittedReference = false;
    std::vector<LevelWarning> m_warnings;
    std::uint64_t m_warningsEdit = ~0ull;

    Tool m_tool = Tool::Place;
    ModuleType m_paletteModule = ModuleType::Corridor;
    int m_paletteRotation = 0;
    std::optional<CellCoord> m_selectedCell;
    int m_selectedLight = -1;
    int m_selectedObject = -1;
    bool m_stroke = false;
    std::optional<CellCoord> m_lastStrokeCell;
    int m_dragLight = -1;
    float m_dragHeight = 0;

    render::Camera m_camera;
    render::ViewMode m_view = render::ViewMode::Full;
    float m_exposure = 1.0f;
    bool m_showGrid = true;
    bool m_flying = false;
    double m_lastMouseX = 0, m_lastMouseY = 0;

    std::string m_path;
    bool m_recoveredUnsaved = false;
    std::optional<Level> m_recovery;
    std::vector<std::string> m_recent;
    std::function<void()> m_pendingAction;
    bool m_unsavedPrompt = false;
    bool m_quit = false;
    bool m_help = false;
    std::string m_status;
    FileBrowser m_browser;
    std::chrono::steady_clock::time_point m_lastAutosave;

    double m_fps = 0, m_renderMs = 0;
    std::deque<double> m_frameTimes;
    /// Where the last frame() spent its time, ms (the benchmark reads it).
    struct FrameTiming {
        double ui = 0;     ///< ImGui's CPU side: new frame, panels, input, Render()
        double render = 0; ///< drawFrame: waiting for the frame before, prepare, record, present
        double total = 0;  ///< the whole frame(), start to end
    } m_frameTiming;
    /// True while a benchmark relights inside the frame itself: frame() leaves the worker idle.
    bool m_relightInFrame = false;
    std::map<std::string, std::pair<float, float>> m_uiMap;
    std::vector<render::PixelRect> m_covered; ///< this frame's opaque windows, framebuffer px
    PanelBackgrounds m_backgrounds;           ///< this frame's panel backgrounds, as clears
    /// Key presses since the last frame, from GLFW's callback: ImGui 1.86 polls key state
    /// once a frame and loses a press released within it (scripted input, fast typists).
    struct KeyPress {
        int key = 0;
        int mods = 0;
    };
    std::vector<KeyPress> m_keyPresses;
    static void onKey(GLFWwindow* window, int key, int scancode, int action, int mods);
};

} // namespace mrt::editor
