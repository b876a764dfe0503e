// mrt-editor: the level editor. Parses arguments and hands off to EditorApp.
#include "EditorApp.h"


#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
    mrt::editor::EditorOptions options;
    CLI::App app{"mrt-editor: build maze levels with live global illumination"};
    app.set_version_flag("--version", std::string("mrt-editor ") + MRT_VERSION);
    app.add_option("level", options.level, "Level file to open (default: a new, empty level)");
    app.add_option("--width", options.width, "Window width")
        ->check(CLI::Range(320, 8192))
        ->capture_default_str();
    app.add_option("--height", options.height, "Window height")
        ->check(CLI::Range(240, 8192))
        ->capture_default_str();
    app.add_option("--bench-frames", options.benchFrames,
                   "Benchmark: N frames with light 0 moving every frame; prints GI and render "
                   "medians and 95th percentiles")
        ->check(CLI::PositiveNumber);
    bool async = false;
    app.add_flag("--bench-async", async,
                 "Benchmark with GI on the worker thread (render only in frame)");
    app.add_option("--shadow-size", options.shadowMapSize, "Shadow cube face size (texels)")
        ->check(CLI::Range(32, 4096))
        ->capture_default_str();
    std::string view = "full";
    app.add_option("--view", view, "View mode to start in")
        ->check(CLI::IsMember(mrt::render::viewModeNames()));
    app.add_flag("--validation", options.validation, "Enable the Vulkan validation layer");
    app.add_option("--ui-map", options.uiMapPath,
                   "Write widget positions as JSON each frame (GUI tests)");
    app.add_option("--autosave-seconds", options.autosaveSeconds,
                   "Autosave an edited level this often")
        ->check(CLI::Range(0.1, 86400.0))
        ->capture_default_str();
    int threads = 0;
    app.add_option("--threads", threads,
                   "Worker threads of the solver (default: all cores; half of them when the "
                   "renderer rasterizes on the CPU)")
        ->check(CLI::NonNegativeNumber);
    CLI11_PARSE(app, argc, argv);
    options.benchSync = !async;
    options.view = *mrt::render::viewModeFromName(view);
    options.solverThreads = threads;
    mrt::editor::EditorApp editor(std::move(options));
    return editor.run();
}
