#include "EditorApp.h"

#include "GiPanel.h"
#include "HelpOverlay.h"
#include "LightsPanel.h"
#include "MainMenu.h"
#include "MapPanel.h"
#include "ObjectsPanel.h"
#include "PalettePanel.h"
#include "StatusBar.h"

#include "LevelGeometry.h"
#include "OffscreenTarget.h"
#include "Renderer.h"
#include "SwapchainTarget.h"
#include "VkCheck.h"
#include "VulkanContext.h"

#include "mrt/level/LevelFiles.h"
#include "mrt/level/LevelIO.h"
#include "mrt/util/ParallelFor.h"

#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

namespace fs = std::filesystem;

namespace mrt::editor {

namespace {

/// The solver's worker threads for a renderer on `context`. With lavapipe on 2 cores, the
/// bench (maze16, 4 lights, a light moving every frame, GI on the worker; runs alternated)
/// gave 29.6 / 28.1 / 28.6 fps with 1 solver thread and 27.5 / 25.8 / 25.8 with 2. One
/// thread also relit faster (3.8-4.3 ms against 4.5-7.5): with two, the solver's threads and
/// lavapipe's took turns on the same cores.
void chooseSolverThreads(const render::VulkanContext& context, int requested) {
    if (requested > 0)
        setWorkerThreadCount(requested);
    else if (context.rasterizesOnCpu())
        setWorkerThreadCount(
            std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / 2));
    else
        setWorkerThreadCount(0);
}

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string stateDir(const char* xdgVar, const char* fallback) {
    if (const char* x = std::getenv(xdgVar); x && *x)
        return std::string(x) + "/mrt-editor";
    const char* home = std::getenv("HOME");
    return std::string(home && *home ? home : "/tmp") + "/" + fallback + "/mrt-editor";
}

/// Where an untitled level autosaves (it has no file of its own yet).
std::string untitledPath() {
    return stateDir("XDG_STATE_HOME", ".local/state") + "/untitled.json";
}
std::string recentPath() {
    return stateDir("XDG_CONFIG_HOME", ".config") + "/recent.json";
}

void checkVk(VkResult r) {
    if (r != VK_SUCCESS) {
        std::fprintf(stderr, "imgui vulkan backend: %s\n", render::vkResultName(r));
        std::abort();
    }
}

struct Percentiles {
    double median = 0, p95 = 0;
};

Percentiles percentiles(std::vector<double> v) {
    if (v.empty())
        return {};
    std::sort(v.begin(), v.end());
    auto at = [&](double q) {
        return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
    };
    return {at(0.5), at(0.95)};
}

} // namespace

EditorApp::EditorApp(EditorOptions options) : m_options(std::move(options)) {
    m_view = m_options.view;
    loadRecent();
    m_lastAutosave = Clock::now();
    if (!m_options.level.empty()) {
        if (!openPath(m_options.level))
            m_path.clear();
    } else if (auto rec = findRecovery(untitledPath()); rec && rec->has_value()) {
        m_recovery = std::move(**rec);
    }
}

EditorApp::~EditorApp() = default;

// --- Level editing ---------------------------------------------------------------------

bool EditorApp::apply(const Command& command) {
    const Status s = m_editor.apply(command);
    if (!s) {
        setStatus(s.error());
        return false;
    }
    return true;
}

void EditorApp::undo() {
    const std::string name = m_editor.undoName();
    if (m_editor.undo())
        setStatus("Undid " + name);
}

void EditorApp::redo() {
    const std::string name = m_editor.redoName();
    if (m_editor.redo())
        setStatus("Redid " + name);
}

void EditorApp::rotatePalette(bool clockwise) {
    m_paletteRotation = (m_paletteRotation + (clockwise ? 90 : 270)) % 360;
}

void EditorApp::beginStroke() {
    m_editor.beginGroup();
    m_stroke = true;
    m_lastStrokeCell.reset();
}

void EditorApp::endStroke() {
    if (m_stroke)
        m_editor.endGroup();
    m_stroke = false;
    m_lastStrokeCell.reset();
}

void EditorApp::useToolAt(CellCoord cell, bool shift) {
    if (m_lastStrokeCell && *m_lastStrokeCell == cell)
        return; // a drag stays in the cell: nothing new
    m_lastStrokeCell = cell;
    const Level& lv = level();
    const int index = lv.findCell(cell.x, cell.z);
    switch (m_tool) {
    case Tool::Place:
        apply(PlaceModule{cell.x, cell.z, m_paletteModule, m_paletteRotation});
        m_selectedCell = cell;
        break;
    case Tool::Erase:
        if (index >= 0)
            apply(EraseCell{cell.x, cell.z, false});
        break;
    case Tool::Rotate:
        if (index >= 0)
            apply(RotateCell{cell.x, cell.z, !shift});
        break;
    case Tool::Paint: apply(PaintCells{{cell}, shift}); break;
    case Tool::Pick:
        if (index >= 0) {
            m_paletteModule = lv.cells[index].module;
            m_paletteRotation = lv.cells[index].rotation;
            m_tool = Tool::Place;
            setStatus(std::string("Picked ") + moduleTypeName(m_paletteModule));
        }
        break;
    case Tool::Select:
        if (index >= 0)
            selectCell(cell);
        else
            selectCell(std::nullopt);
        break;
    }
}

void EditorApp::addLight(LightType type) {
    const Level& lv = level();
    const double s = lv.cellSize;
    Vec3 p{0.5 * s, 0.65 * s, 0.5 * s};
    if (m_selectedCell && lv.findCell(m_selectedCell->x, m_selectedCell->z) >= 0)
        p = {(m_selectedCell->x + 0.5) * s, 0.65 * s, (m_selectedCell->z + 0.5) * s};
    else if (!lv.cells.empty()) {
        const Cell& c = lv.cells[lv.cells.size() / 2];
        p = {(c.x + 0.5) * s, 0.65 * s, (c.z + 0.5) * s};
    }
    Light light;
    light.type = type;
    light.position = p;
    light.intensity = type == LightType::Spot ? Vec3{40, 36, 30} : Vec3{20, 18, 15};
    if (apply(AddLight{light}))
        selectLight(static_cast<int>(level().lights.size()) - 1);
}

void EditorApp::deleteSelection() {
    if (m_selectedLight >= 0 && m_selectedLight < static_cast<int>(level().lights.size())) {
        apply(RemoveLight{m_selectedLight});
        m_selectedLight = -1;
    } else if (m_selectedCell && level().findCell(m_selectedCell->x, m_selectedCell->z) >= 0) {
        apply(EraseCell{m_selectedCell->x, m_selectedCell->z, false});
        m_selectedCell.reset();
    }
}

void EditorApp::frameSelection() {
    const Level& lv = level();
    const float s = float(lv.cellSize);
    const float aspect =
        m_target ? float(m_target->extent().width) / float(std::max(1u, m_target->extent().height))
                 : 16.0f / 9.0f;
    if (m_selectedCell) {
        m_camera.frame({m_selectedCell->x * s, 0, m_selectedCell->z * s},
                       {(m_selectedCell->x + 1) * s, s, (m_selectedCell->z + 1) * s}, aspect);
    } else if (m_selectedLight >= 0 && m_selectedLight < static_cast<int>(lv.lights.size())) {
        const Vec3& p = lv.lights[m_selectedLight].position;
        const glm::vec3 c(p.x, p.y, p.z);
        m_camera.frame(c - glm::vec3(s * 0.75f), c + glm::vec3(s * 0.75f), aspect);
    } else if (!lv.cells.empty()) {
        render::LevelGeometry g(lv, 1);
        m_camera.frame(g.boundsMin(), g.boundsMax(), aspect);
    } else {
        m_camera.frame({0, 0, 0}, {8 * s, s, 8 * s}, aspect);
    }
}

RelightSettings EditorApp::relightSettings() const {
    auto s = relightSettingsFromJson(level().settings, "settings");
    return s ? *s : RelightSettings{};
}

void EditorApp::setStatus(const std::string& message) {
    m_status = message;
    std::fprintf(stderr, "mrt-editor: %s\n", message.c_str());
}

// --- Files ---------------------------------------------------------------------------------

void EditorApp::guardUnsaved(std::function<void()> action) {
    if (!dirty()) {
        action();
        return;
    }
    m_pendingAction = std::move(action);
    m_unsavedPrompt = true;
}

void EditorApp::newLevel() {
    m_editor.setLevel(Level{});
    m_path.clear();
    m_recoveredUnsaved = false;
    m_selectedCell.reset();
    m_selectedLight = -1;
    frameSelection();
    setStatus("New level");
}

void EditorApp::openDialog() {
    m_browser.open(FileBrowser::Mode::Open, m_path);
}

bool EditorApp::openPath(const std::string& path) {
    auto loaded = loadLevel(path);
    if (!loaded) {
        setStatus(loaded.error());
        return false;
    }
    m_editor.setLevel(std::move(*loaded));
    m_path = path;
    m_recoveredUnsaved = false;
    m_selectedCell.reset();
    m_selectedLight = -1;
    addRecent(path);
    frameSelection();
    setStatus("Opened " + path);
    if (auto rec = findRecovery(path); rec && rec->has_value())
        m_recovery = std::move(**rec);
    return true;
}

void EditorApp::save() {
    if (m_path.empty())
        saveAsDialog();
    else
        savePath(m_path);
}

void EditorApp::saveAsDialog() {
    m_browser.open(FileBrowser::Mode::Save, m_path);
}

bool EditorApp::savePath(const std::string& path) {
    if (Status s = saveLevelWithBackup(level(), path); !s) {
        setStatus(s.error());
        return false;
    }
    discardAutosave(m_path.empty() ? untitledPath() : m_path);
    m_path = path;
    m_editor.markClean();
    m_recoveredUnsaved = false;
    addRecent(path);
    setStatus("Saved " + path);
    return true;
}

void EditorApp::quit() {
    guardUnsaved([this] { m_quit = true; });
}

void EditorApp::autosave() {
    if (!dirty() || std::chrono::duration<double>(Clock::now() - m_lastAutosave).count() <
                        m_options.autosaveSeconds)
        return;
    m_lastAutosave = Clock::now();
    const std::string target = m_path.empty() ? untitledPath() : m_path;
    std::error_code ec;
    fs::create_directories(fs::path(target).parent_path(), ec);
    if (Status s = writeAutosave(level(), target); !s)
        setStatus(s.error());
}

void EditorApp::loadRecent() {
    std::ifstream in(recentPath());
    if (!in)
        return;
    try {
        const Json j = Json::parse(in);
        for (const auto& p : j)
            if (p.is_string())
                m_recent.push_back(p.get<std::string>());
    } catch (const std::exception&) {
        m_recent.clear(); // a broken list is only a convenience lost
    }
}

void EditorApp::addRecent(const std::string& path) {
    std::error_code ec;
    const std::string abs = fs::absolute(path, ec).string();
    m_recent.erase(std::remove(m_recent.begin(), m_recent.end(), abs), m_recent.end());
    m_recent.insert(m_recent.begin(), abs);
    if (m_recent.size() > 8)
        m_recent.resize(8);
    fs::create_directories(fs::path(recentPath()).parent_path(), ec);
    std::ofstream out(recentPath());
    out << Json(m_recent).dump(2) << "\n";
}

// --- UI map for GUI tests ----------------------------------------------------------------

void EditorApp::markItem(const std::string& name) {
    if (m_options.uiMapPath.empty())
        return;
    const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
    m_uiMap[name] = {0.5f * (lo.x + hi.x), 0.5f * (lo.y + hi.y)};
}

void EditorApp::markPoint(const std::string& name, float x, float y) {
    if (!m_options.uiMapPath.empty())
        m_uiMap[name] = {x, y};
}

void EditorApp::coverWithWindow() {
    // Inside by a pixel on every side: the window's edge pixels may be partly covered.
    const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
    const ImVec2 lo = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
    const int x0 = int(std::ceil(lo.x * scale.x)) + 1, y0 = int(std::ceil(lo.y * scale.y)) + 1;
    const int x1 = int(std::floor((lo.x + size.x) * scale.x)) - 1;
    const int y1 = int(std::floor((lo.y + size.y) * scale.y)) - 1;
    if (x1 > x0 && y1 > y0)
        m_covered.push_back({x0, y0, x1 - x0, y1 - y0});
}

bool EditorApp::beginPanel(const char* name, ImGuiWindowFlags flags) {
    if (!ImGui::Begin(name, nullptr, flags | ImGuiWindowFlags_NoBackground))
        return false;
    m_backgrounds.windowBackground(!(flags & ImGuiWindowFlags_NoTitleBar));
    coverWithWindow();
    return true;
}

void EditorApp::writeUiMap() {
    if (m_options.uiMapPath.empty())
        return;
    Json j = Json::object();
    for (const auto& [name, p] : m_uiMap)
        j[name] = {p.first, p.second};
    j["dirty"] = dirty();
    j["cells"] = level().cells.size();
    j["lights"] = level().lights.size();
    j["browser_open"] = m_browser.isOpen();
    j["recovery_open"] = m_recovery.has_value();
    const std::string temp = m_options.uiMapPath + ".tmp";
    {
        std::ofstream out(temp);
        out << j.dump() << "\n";
    }
    std::error_code ec;
    fs::rename(temp, m_options.uiMapPath, ec);
}

// --- Frame ---------------------------------------------------------------------------------

render::RenderScene EditorApp::scene() const {
    render::RenderScene s;
    s.level = &level();
    s.lit = m_lit;
    const RelightSettings settings = relightSettings();
    s.resolution = settings.resolution > 0 ? settings.resolution : kDefaultResolution;
    s.camera = m_camera;
    s.view = m_view;
    s.exposure = m_exposure;
    s.showGrid = m_showGrid;
    s.selectedCell = m_selectedCell ? level().findCell(m_selectedCell->x, m_selectedCell->z) : -1;
    s.selectedLight = m_selectedLight;
    s.selectedObject = m_selectedObject;
    s.covered = m_covered;
    double mx = 0, my = 0;
    if (m_window && !ImGui::GetIO().WantCaptureMouse) {
        glfwGetCursorPos(m_window, &mx, &my);
        if (auto c = cellUnderMouse(float(mx), float(my)))
            s.hoveredCell = level().findCell(c->x, c->z);
    }
    return s;
}

void EditorApp::pollRelight(bool force) {
    if (auto result = m_worker.takeResult())
        m_lit = std::move(*result);
    const RelightSettings settings = relightSettings();
    const bool wantReference = m_view == render::ViewMode::Error;
    const bool settingsChanged = settings.method != m_submittedSettings.method ||
                                 settings.k != m_submittedSettings.k ||
                                 settings.depth != m_submittedSettings.depth ||
                                 settings.carry != m_submittedSettings.carry ||
                                 settings.bounceTolerance != m_submittedSettings.bounceTolerance ||
                                 settings.basis != m_submittedSettings.basis ||
                                 settings.tolerance != m_submittedSettings.tolerance ||
                                 settings.resolution != m_submittedSettings.resolution;
    if (force || m_editor.editCount() != m_submittedEdit || settingsChanged ||
        (wantReference && !m_submittedReference)) {
        m_submittedEdit = m_editor.editCount();
        m_submittedSettings = settings;
        m_submittedReference = wantReference;
        m_worker.submit(std::make_shared<const Level>(level()), settings, wantReference);
    }
    if (m_warningsEdit != m_editor.editCount()) {
        m_warningsEdit = m_editor.editCount();
        m_warnings = levelWarnings(level());
    }
}

std::optional<CellCoord> EditorApp::cellUnderMouse(float x, float y) const {
    if (!m_target)
        return std::nullopt;
    const VkExtent2D e = m_target->extent();
    glm::vec3 o, d;
    m_camera.rayThrough(x, y, int(e.width), int(e.height), o, d);
    if (std::abs(d.y) < 1e-6f)
        return std::nullopt;
    const float t = -o.y / d.y;
    if (t <= 0)
        return std::nullopt;
    const glm::vec3 p = o + d * t;
    const float s = float(level().cellSize);
    return CellCoord{int(std::floor(p.x / s)), int(std::floor(p.z / s))};
}

void EditorApp::onKey(GLFWwindow* window, int key, int, int action, int mods) {
    auto* self = static_cast<EditorApp*>(glfwGetWindowUserPointer(window));
    if (self && (action == GLFW_PRESS || action == GLFW_REPEAT))
        self->m_keyPresses.push_back({key, mods});
}

void EditorApp::handleShortcuts() {
    ImGuiIO& io = ImGui::GetIO();
    std::vector<KeyPress> presses;
    presses.swap(m_keyPresses);
    for (const KeyPress& k : presses) {
        const bool ctrl = k.mods & GLFW_MOD_CONTROL, shift = k.mods & GLFW_MOD_SHIFT;
        if (m_browser.isOpen()) {
            if (k.key == GLFW_KEY_ENTER || k.key == GLFW_KEY_KP_ENTER)
                m_browser.requestAccept();
            else if (k.key == GLFW_KEY_ESCAPE)
                m_browser.close();
            continue;
        }
        if (io.WantTextInput || ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId))
            continue;
        if (ctrl) {
            if (k.key == GLFW_KEY_Z)
                shift ? redo() : undo();
            else if (k.key == GLFW_KEY_Y)
                redo();
            else if (k.key == GLFW_KEY_S)
                shift ? saveAsDialog() : save();
            else if (k.key == GLFW_KEY_O)
                guardUnsaved([this] { openDialog(); });
            else if (k.key == GLFW_KEY_N)
                guardUnsaved([this] { newLevel(); });
            else if (k.key == GLFW_KEY_Q)
                quit();
            continue;
        }
        if (k.key == GLFW_KEY_F1)
            m_help = !m_help;
        if (glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS)
            continue; // W A S D Q E fly the camera
        switch (k.key) {
        case GLFW_KEY_B: setTool(Tool::Place); break;
        case GLFW_KEY_E: setTool(Tool::Erase); break;
        case GLFW_KEY_R: setTool(Tool::Rotate); break;
        case GLFW_KEY_P: setTool(Tool::Paint); break;
        case GLFW_KEY_I: setTool(Tool::Pick); break;
        case GLFW_KEY_S: setTool(Tool::Select); break;
        case GLFW_KEY_Z:
            if (m_tool == Tool::Select && m_selectedCell &&
                level().findCell(m_selectedCell->x, m_selectedCell->z) >= 0)
                apply(RotateCell{m_selectedCell->x, m_selectedCell->z, !shift});
            else
                rotatePalette(!shift);
            break;
        case GLFW_KEY_L: addLight(shift ? LightType::Spot : LightType::Point); break;
        case GLFW_KEY_DELETE: deleteSelection(); break;
        case GLFW_KEY_F: frameSelection(); break;
        case GLFW_KEY_ESCAPE:
            if (m_editor.inGroup())
                m_editor.cancelGroup();
            m_help = false;
            break;
        default:
            if (k.key >= GLFW_KEY_1 && k.key < GLFW_KEY_1 + kModuleTypeCount)
                m_paletteModule = kAllModuleTypes[k.key - GLFW_KEY_1];
        }
    }
}

void EditorApp::handleViewportMouse() {
    ImGuiIO& io = ImGui::GetIO();
    double mx, my;
    glfwGetCursorPos(m_window, &mx, &my);
    const float dx = float(mx - m_lastMouseX), dy = float(my - m_lastMouseY);
    m_lastMouseX = mx;
    m_lastMouseY = my;
    const bool left = glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    const bool middle = glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    const bool alt = glfwGetKey(m_window, GLFW_KEY_LEFT_ALT) == GLFW_PRESS ||
                     glfwGetKey(m_window, GLFW_KEY_RIGHT_ALT) == GLFW_PRESS;
    const VkExtent2D e = m_target->extent();
    const bool overUi = io.WantCaptureMouse;

    // Ongoing drags continue even over panels; new ones start only over the 3D view.
    if (m_dragLight >= 0) {
        if (!left) {
            m_editor.endGroup();
            m_dragLight = -1;
        } else if (m_dragLight < static_cast<int>(level().lights.size())) {
            glm::vec3 o, d;
            m_camera.rayThrough(float(mx), float(my), int(e.width), int(e.height), o, d);
            if (std::abs(d.y) > 1e-6f) {
                const float t = (m_dragHeight - o.y) / d.y;
                if (t > 0) {
                    const glm::vec3 p = o + d * t;
                    const Vec3 np{p.x, m_dragHeight, p.z};
                    if (np != level().lights[m_dragLight].position)
                        apply(MoveLight{m_dragLight, np});
                }
            }
        }
    } else if (m_stroke && !ImGui::IsAnyItemActive()) {
        if (!left)
            endStroke();
        else if (!overUi &&
                 (m_tool == Tool::Place || m_tool == Tool::Erase || m_tool == Tool::Paint))
            if (auto c = cellUnderMouse(float(mx), float(my)))
                useToolAt(*c, io.KeyShift);
    } else if (!overUi && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && !alt) {
        // A light gizmo under the cursor starts a drag; else the tool applies.
        int best = -1;
        float bestD = 14.0f;
        for (int i = 0; i < static_cast<int>(level().lights.size()); ++i) {
            const Vec3& p = level().lights[i].position;
            if (auto q = m_camera.project({p.x, p.y, p.z}, int(e.width), int(e.height))) {
                const float dist = std::hypot(q->x - float(mx), q->y - float(my));
                if (dist < bestD)
                    bestD = dist, best = i;
            }
        }
        if (best >= 0) {
            m_dragLight = best;
            m_dragHeight = float(level().lights[best].position.y);
            selectLight(best);
            m_editor.beginGroup("Move light");
        } else if (auto c = cellUnderMouse(float(mx), float(my))) {
            beginStroke();
            useToolAt(*c, io.KeyShift);
        }
    }

    // Camera.
    const float h = float(std::max(1u, e.height));
    if (!overUi || right || middle) {
        if (right) {
            const bool flyKeys = glfwGetKey(m_window, GLFW_KEY_W) == GLFW_PRESS ||
                                 glfwGetKey(m_window, GLFW_KEY_A) == GLFW_PRESS ||
                                 glfwGetKey(m_window, GLFW_KEY_S) == GLFW_PRESS ||
                                 glfwGetKey(m_window, GLFW_KEY_D) == GLFW_PRESS ||
                                 glfwGetKey(m_window, GLFW_KEY_Q) == GLFW_PRESS ||
                                 glfwGetKey(m_window, GLFW_KEY_E) == GLFW_PRESS;
            m_flying = m_flying || flyKeys;
            if (m_flying) {
                m_camera.look(dx * 0.004f, dy * 0.004f);
                const float speed = 8.0f * io.DeltaTime * (io.KeyShift ? 3.0f : 1.0f);
                auto key = [&](int k) {
                    return glfwGetKey(m_window, k) == GLFW_PRESS ? 1.0f : 0.0f;
                };
                m_camera.fly((key(GLFW_KEY_W) - key(GLFW_KEY_S)) * speed,
                             (key(GLFW_KEY_D) - key(GLFW_KEY_A)) * speed,
                             (key(GLFW_KEY_E) - key(GLFW_KEY_Q)) * speed);
            } else {
                m_camera.orbit(dx * 0.006f, dy * 0.006f);
            }
        } else {
            m_flying = false;
            if (left && alt && !overUi)
                m_camera.orbit(dx * 0.006f, dy * 0.006f);
            if (middle)
                m_camera.pan(dx / h, -dy / h);
        }
    }
    if (!overUi && io.MouseWheel != 0)
        m_camera.zoom(std::pow(0.88f, io.MouseWheel));
}

void EditorApp::drawUnsavedPrompt() {
    if (m_unsavedPrompt) {
        ImGui::OpenPopup("Unsaved changes");
        m_unsavedPrompt = false;
    }
    ImGui::SetNextWindowPos(
        ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.5f),
        ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
    if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::Text("%s has unsaved changes.", m_path.empty() ? "The level" : m_path.c_str());
        if (ImGui::Button("Save")) {
            if (!m_path.empty() && savePath(m_path) && m_pendingAction)
                m_pendingAction();
            else if (m_path.empty())
                saveAsDialog();
            m_pendingAction = nullptr;
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Discard")) {
            if (m_pendingAction)
                m_pendingAction();
            m_pendingAction = nullptr;
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) {
            m_pendingAction = nullptr;
            ImGui::CloseCurrentPopup();
        }
        ImGui::EndPopup();
    }
}

void EditorApp::drawRecoveryPrompt() {
    if (!m_recovery)
        return;
    if (!ImGui::IsPopupOpen("Recover autosave"))
        ImGui::OpenPopup("Recover autosave");
    ImGui::SetNextWindowPos(
        ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.5f),
        ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
    if (ImGui::BeginPopupModal("Recover autosave", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::Text("An autosave of %s from a session that did not save exists.",
                    m_path.empty() ? "an untitled level" : m_path.c_str());
        const bool recover = ImGui::Button("Recover");
        markItem("recover_button");
        if (recover) {
            m_editor.setLevel(std::move(*m_recovery));
            m_recoveredUnsaved = true;
            m_recovery.reset();
            frameSelection();
            setStatus("Recovered the autosave (not saved yet)");
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Discard autosave")) {
            discardAutosave(m_path.empty() ? untitledPath() : m_path);
            m_recovery.reset();
            ImGui::CloseCurrentPopup();
        }
        ImGui::EndPopup();
    }
}

void EditorApp::drawUi() {
    m_covered.clear();
    m_backgrounds.reset();
    static MainMenu menu;
    static PalettePanel palette;
    static MapPanel map;
    static LightsPanel lights;
    static ObjectsPanel objects;
    static GiPanel gi;
    static HelpOverlay help;
    static StatusBar status;
    menu.draw(*this);
    palette.draw(*this);
    map.draw(*this);
    lights.draw(*this);
    objects.draw(*this);
    gi.draw(*this);
    status.draw(*this);
    help.draw(*this);
    if (auto chosen = m_browser.draw(*this)) {
        if (m_browser.mode() == FileBrowser::Mode::Open)
            openPath(*chosen);
        else if (savePath(*chosen) && m_pendingAction) {
            m_pendingAction();
            m_pendingAction = nullptr;
        }
    }
    drawUnsavedPrompt();
    drawRecoveryPrompt();
    if (m_view == render::ViewMode::Error) {
        // Labels of the heat-map legend the renderer draws at the bottom left.
        const ImVec2 d = ImGui::GetIO().DisplaySize;
        ImDrawList* dl = ImGui::GetForegroundDrawList();
        const float y = d.y * (0.5f + 0.5f * 0.92f) + 2.0f;
        dl->AddText(ImVec2(d.x * 0.025f, y), IM_COL32_WHITE, "0");
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g W/m^2",
                      m_renderer ? m_renderer->stats().errorScale : 0.0);
        dl->AddText(ImVec2(d.x * 0.325f - 40, y), IM_COL32_WHITE, buf);
    }
}

void EditorApp::frame() {
    const auto start = Clock::now();
    glfwPollEvents();
    if (glfwWindowShouldClose(m_window)) {
        glfwSetWindowShouldClose(m_window, GLFW_FALSE);
        quit();
    }
    if (!m_relightInFrame)
        pollRelight(false);
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    m_uiMap.clear();
    handleShortcuts();
    drawUi();
    handleViewportMouse();
    ImGui::Render();
    if (!m_relightInFrame)
        pollRelight(false); // an edit this frame is relit from now on
    const render::RenderScene s = scene();
    const auto renderStart = Clock::now();
    // Not waited for here: on a GPU the next frame's input and ImGui run while the device
    // draws this one (drawFrame waits for it before touching its buffers). With lavapipe the
    // present itself waits for the rendering, then copies the image to the X server.
    m_target->drawFrame(*m_renderer, s, [this](VkCommandBuffer cmd) {
        m_backgrounds.render(ImGui::GetDrawData(), cmd);
    });
    m_renderMs = msSince(renderStart);
    autosave();
    writeUiMap();
    m_frameTiming = {std::chrono::duration<double, std::milli>(renderStart - start).count(),
                     m_renderMs, msSince(start)};
    m_frameTimes.push_back(m_frameTiming.total);
    if (m_frameTimes.size() > 30)
        m_frameTimes.pop_front();
    double sum = 0;
    for (double t : m_frameTimes)
        sum += t;
    m_fps = sum > 0 ? 1000.0 * m_frameTimes.size() / sum : 0;
}

int EditorApp::run() {
    if (!glfwInit()) {
        if (m_options.benchFrames > 0)
            return runOffscreenBenchmark();
        std::fprintf(
            stderr,
            "mrt-editor: cannot open a window: no display (DISPLAY=%s). To render a level "
            "without a display use `mrt render LEVEL -o out.png`; to try the editor "
            "headless run it under `xvfb-run -a -s \"-screen 0 1280x720x24\" mrt-editor`.\n",
            std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "unset");
        return 1;
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    m_window = glfwCreateWindow(m_options.width, m_options.height, "mrt-editor", nullptr, nullptr);
    if (!m_window) {
        std::fprintf(stderr, "mrt-editor: cannot create a window; use `mrt render` headless\n");
        glfwTerminate();
        return 1;
    }
    render::VulkanContextOptions co;
    co.validation = m_options.validation;
    std::uint32_t extCount = 0;
    const char** ext = glfwGetRequiredInstanceExtensions(&extCount);
    co.instanceExtensions.assign(ext, ext + extCount);
    co.createSurface = [this](VkInstance instance) {
        VkSurfaceKHR surface;
        MRT_VK_CHECK(glfwCreateWindowSurface(instance, m_window, nullptr, &surface));
        return surface;
    };
    m_context = std::make_unique<render::VulkanContext>(co);
    chooseSolverThreads(*m_context, m_options.solverThreads);
    m_target = std::make_unique<render::SwapchainTarget>(*m_context, [this] {
        int w = 0, h = 0;
        glfwGetFramebufferSize(m_window, &w, &h);
        return VkExtent2D{std::uint32_t(std::max(w, 0)), std::uint32_t(std::max(h, 0))};
    });
    render::RendererOptions ro;
    ro.shadowMapSize = m_options.shadowMapSize;
    m_renderer = std::make_unique<render::Renderer>(*m_context, m_target->renderPass(), ro);

    // Dear ImGui 1.86 on the same render pass, drawn after the 3D view.
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    ImGui::StyleColorsDark();
    // Opaque panels: the 3D view under them is not shaded at all (coverWithWindow).
    ImGui::GetStyle().Colors[ImGuiCol_WindowBg].w = 1.0f;
    // Our key callback first: ImGui's backend chains to it.
    glfwSetWindowUserPointer(m_window, this);
    glfwSetKeyCallback(m_window, &EditorApp::onKey);
    ImGui_ImplGlfw_InitForVulkan(m_window, true);
    VkDescriptorPoolSize poolSizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pi.maxSets = 16;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = poolSizes;
    MRT_VK_CHECK(vkCreateDescriptorPool(m_context->device(), &pi, nullptr, &m_imguiPool));
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = m_context->instance();
    info.PhysicalDevice = m_context->physicalDevice();
    info.Device = m_context->device();
    info.QueueFamily = m_context->queueFamily();
    info.Queue = m_context->queue();
    info.DescriptorPool = m_imguiPool;
    info.MinImageCount = std::max(2u, m_target->imageCount());
    info.ImageCount = std::max(2u, m_target->imageCount());
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = checkVk;
    ImGui_ImplVulkan_Init(&info, m_target->renderPass());
    m_context->submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();

    frameSelection();
    glfwGetCursorPos(m_window, &m_lastMouseX, &m_lastMouseY);
    int code = 0;
    if (m_options.benchFrames > 0) {
        code = runBenchmark();
    } else {
        while (!m_quit)
            frame();
    }
    m_target->waitIdle();
    vkDeviceWaitIdle(m_context->device());
    ImGui_ImplVulkan_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    vkDestroyDescriptorPool(m_context->device(), m_imguiPool, nullptr);
    m_renderer.reset();
    m_target.reset();
    const int messages = m_context->validationMessageCount();
    m_context.reset();
    glfwDestroyWindow(m_window);
    glfwTerminate();
    if (messages > 0) {
        std::fprintf(stderr, "mrt-editor: %d Vulkan validation messages\n", messages);
        return code == 0 ? 1 : code;
    }
    return code;
}

// --- Benchmark ---------------------------------------------------------------------------

namespace {

/// Light 0 circles its start position, a quarter cell across, one step per frame.
Vec3 benchLightPosition(const Vec3& start, double cellSize, int frame) {
    const double a = frame * 2.0 * 3.14159265358979 / 90.0, r = 0.22 * cellSize;
    return {start.x + r * std::cos(a) - r, start.y, start.z + r * std::sin(a)};
}

void printBench(const char* where, const Level& level, int frames, unsigned w, unsigned h,
                const std::string& device, const std::vector<double>& gi,
                const std::vector<double>& render, const std::vector<double>& total,
                const std::vector<double>& shadows, bool sync, const std::vector<double>& prepare,
                const std::vector<double>& gpuShadow, const std::vector<double>& gpuMain,
                const std::vector<double>* ui = nullptr) {
    const Percentiles g = percentiles(gi), r = percentiles(render), t = percentiles(total);
    double shadowMean = 0;
    for (double s : shadows)
        shadowMean += s / std::max<std::size_t>(1, shadows.size());
    std::printf("bench %s: %d frames of %s (%zu cells, %zu lights, light 0 moving every frame), "
                "%ux%u on %s, %d solver threads\n",
                where, frames, level.name.c_str(), level.cells.size(), level.lights.size(), w, h,
                device.c_str(), workerThreadCount());
    std::printf("  GI (%s)   median %8.2f ms  p95 %8.2f ms\n",
                sync ? "in frame" : "worker, per relight", g.median, g.p95);
    if (ui) {
        const Percentiles u = percentiles(*ui);
        std::printf("  UI (ImGui, input)  median %8.2f ms  p95 %8.2f ms\n", u.median, u.p95);
    }
    std::printf(
        "  render       median %8.2f ms  p95 %8.2f ms  (shadow maps redrawn per frame: %.2f)\n",
        r.median, r.p95, shadowMean);
    const Percentiles p = percentiles(prepare), gs = percentiles(gpuShadow),
                      gm = percentiles(gpuMain);
    std::printf("    of which   CPU prepare median %.2f ms; device: shadow passes median %.2f ms "
                "(p95 %.2f), "
                "main pass + UI median %.2f ms (p95 %.2f)%s\n",
                p.median, gs.median, gs.p95, gm.median, gm.p95,
                ui ? "; render also waits for the frame before" : "");
    std::printf("  frame        median %8.2f ms  p95 %8.2f ms  -> %.1f fps (median)\n", t.median,
                t.p95, t.median > 0 ? 1000.0 / t.median : 0.0);
}

} // namespace

int EditorApp::runBenchmark() {
    if (level().lights.empty()) {
        std::fprintf(stderr, "mrt-editor: --bench-frames needs a level with a light\n");
        return 2;
    }
    // Each benchmark frame is the editor's own frame(), so it measures what a user sees,
    // input, UI, preparation, drawing and presenting; the time of a frame is start to start.
    Relighter relighter;
    m_relightInFrame = m_options.benchSync;
    const Vec3 start = level().lights[0].position;
    std::vector<double> gi, render, total, shadows, prepare, gpuShadow, gpuMain, ui;
    const int warmup = 3;
    for (int f = 0; f < m_options.benchFrames + warmup; ++f) {
        const auto t0 = Clock::now();
        apply(MoveLight{0, benchLightPosition(start, level().cellSize, f)});
        double giMs = 0;
        if (m_options.benchSync) {
            const auto tg = Clock::now();
            auto lighting = relighter.relight(level(), relightSettings());
            if (!lighting) {
                std::fprintf(stderr, "mrt-editor: %s\n", lighting.error().c_str());
                return 1;
            }
            m_lit = {std::make_shared<const Level>(level()), *lighting, nullptr};
            giMs = msSince(tg);
        }
        frame();
        if (!m_options.benchSync && m_lit.lighting &&
            (gi.empty() || gi.back() != m_lit.lighting->milliseconds))
            giMs = m_lit.lighting->milliseconds;
        if (f >= warmup) {
            if (m_options.benchSync || giMs > 0)
                gi.push_back(giMs);
            ui.push_back(m_frameTiming.ui);
            render.push_back(m_frameTiming.render);
            total.push_back(msSince(t0));
            shadows.push_back(m_renderer->stats().shadowMapsRendered);
            prepare.push_back(m_renderer->stats().prepareMs);
            gpuShadow.push_back(m_renderer->stats().gpuShadowMs);
            gpuMain.push_back(m_renderer->stats().gpuMainMs);
        }
    }
    m_target->waitIdle();
    m_relightInFrame = false;
    printBench("window", level(), m_options.benchFrames, m_target->extent().width,
               m_target->extent().height, m_context->deviceName(), gi, render, total, shadows,
               m_options.benchSync, prepare, gpuShadow, gpuMain, &ui);
    return 0;
}

int EditorApp::runOffscreenBenchmark() {
    if (level().lights.empty()) {
        std::fprintf(stderr, "mrt-editor: --bench-frames needs a level with a light\n");
        return 2;
    }
    render::VulkanContextOptions co;
    co.validation = m_options.validation;
    render::VulkanContext context(co);
    chooseSolverThreads(context, m_options.solverThreads);
    render::OffscreenTarget target(context, unsigned(m_options.width), unsigned(m_options.height));
    render::RendererOptions ro;
    ro.shadowMapSize = m_options.shadowMapSize;
    render::Renderer renderer(context, target.renderPass(), ro);
    Relighter relighter;
    render::LevelGeometry g(level(), 1);
    m_camera.frame(g.boundsMin(), g.boundsMax(), float(m_options.width) / float(m_options.height));
    const Vec3 start = level().lights[0].position;
    std::vector<double> gi, render, total, shadows, prepare, gpuShadow, gpuMain;
    const int warmup = 3;
    for (int f = 0; f < m_options.benchFrames + warmup; ++f) {
        const auto t0 = Clock::now();
        apply(MoveLight{0, benchLightPosition(start, level().cellSize, f)});
        const auto tg = Clock::now();
        auto lighting = relighter.relight(level(), relightSettings());
        if (!lighting) {
            std::fprintf(stderr, "mrt-editor: %s\n", lighting.error().c_str());
            return 1;
        }
        m_lit = {std::make_shared<const Level>(level()), *lighting, nullptr};
        const double giMs = msSince(tg);
        const auto tr = Clock::now();
        render::RenderScene s;
        s.level = &level();
        s.lit = m_lit;
        s.view = m_view;
        s.resolution = (*lighting)->mesh->resolution();
        s.camera = m_camera;
        target.render(renderer, s);
        const double renderMs = msSince(tr);
        if (f >= warmup) {
            gi.push_back(giMs);
            render.push_back(renderMs);
            total.push_back(msSince(t0));
            shadows.push_back(renderer.stats().shadowMapsRendered);
            prepare.push_back(renderer.stats().prepareMs);
            gpuShadow.push_back(renderer.stats().gpuShadowMs);
            gpuMain.push_back(renderer.stats().gpuMainMs);
        }
    }
    printBench("offscreen (no display)", level(), m_options.benchFrames, target.extent().width,
               target.extent().height, context.deviceName(), gi, render, total, shadows, true,
               prepare, gpuShadow, gpuMain);
    return context.validationMessageCount() > 0 ? 1 : 0;
}

} // namespace mrt::editor
