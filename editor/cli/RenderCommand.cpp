#include "Commands.h"
#include "ExitCode.h"

#include "Camera.h"
#include "OffscreenTarget.h"
#include "PngFile.h"
#include "Renderer.h"
#include "VulkanContext.h"

#include "mrt/level/LevelIO.h"
#include "mrt/runtime/Relighter.h"

#include <chrono>
#include <cstdio>

namespace mrt::cli {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

} // namespace

int runRender(const RenderOptions& options) {
    const auto start = Clock::now();
    auto loaded = loadLevel(options.level);
    if (!loaded)
        return fail(kExitBadInput, loaded.error());
    auto level = std::make_shared<const Level>(std::move(*loaded));
    const auto view = render::viewModeFromName(options.view);
    if (!view)
        return fail(kExitBadInput,
                    "--view: expected full, direct, indirect, albedo, error, wireframe or probes");

    // Relight settings: the level's settings, then the flags.
    auto settings = relightSettingsFromJson(level->settings, options.level + ": settings");
    if (!settings)
        return fail(kExitBadInput, settings.error());
    if (!options.method.empty())
        settings->method =
            options.method == "reference" ? RelightMethod::Reference : RelightMethod::Mrt;
    if (options.resolution > 0)
        settings->resolution = options.resolution;
    if (options.k > 0)
        settings->k = options.k;
    if (options.depth >= 0)
        settings->depth = options.depth;
    if (options.noCarry)
        settings->carry = false;
    if (!options.basis.empty())
        settings->basis = options.basis;
    if (options.tolerance > 0)
        settings->tolerance = options.tolerance;
    if (!options.probeDirect.empty())
        settings->probeDirect = options.probeDirect;
    if (!options.reconstruct.empty())
        settings->reconstruct = options.reconstruct;
    if (!options.project.empty())
        settings->project = options.project;

    auto t = Clock::now();
    Relighter relighter;
    auto lighting = relighter.relight(*level, *settings);
    if (!lighting)
        return fail(kExitRuntime, lighting.error());
    const double relightMs = msSince(t);
    render::LitLevel lit{level, *lighting, nullptr};
    double referenceMs = 0;
    if (*view == render::ViewMode::Error) {
        t = Clock::now();
        RelightSettings reference = *settings;
        reference.method = RelightMethod::Reference;
        auto ref = relighter.relight(*level, reference);
        if (!ref)
            return fail(kExitRuntime, ref.error());
        lit.reference = *ref;
        referenceMs = msSince(t);
    }

    t = Clock::now();
    render::VulkanContextOptions contextOptions;
    contextOptions.validation = options.validation;
    render::VulkanContext context(contextOptions);
    render::OffscreenTarget target(context, options.width, options.height);
    render::RendererOptions rendererOptions;
    rendererOptions.shadowMapSize = options.shadowMapSize;
    render::Renderer renderer(context, target.renderPass(), rendererOptions);
    const double setupMs = msSince(t);

    render::RenderScene scene;
    scene.level = level.get();
    scene.lit = lit;
    scene.resolution = (*lighting)->mesh->resolution();
    scene.view = *view;
    scene.exposure = static_cast<float>(options.exposure);
    scene.showGrid = !options.noOverlay;
    scene.showGizmos = !options.noOverlay;
    render::LevelGeometry bounds(*level, 1);
    scene.camera.frame(bounds.boundsMin(), bounds.boundsMax(),
                       float(options.width) / float(options.height));
    if (options.cameraPos.size() == 3)
        scene.camera.setPosition(
            {options.cameraPos[0], options.cameraPos[1], options.cameraPos[2]});
    if (options.cameraTarget.size() == 3)
        scene.camera.setTarget(
            {options.cameraTarget[0], options.cameraTarget[1], options.cameraTarget[2]});

    t = Clock::now();
    render::Image image;
    image.width = static_cast<int>(options.width);
    image.height = static_cast<int>(options.height);
    image.rgba = target.render(renderer, scene);
    const double renderMs = msSince(t);
    t = Clock::now();
    if (Status s = render::writePng(options.output, image); !s)
        return fail(kExitRuntime, s.error());
    const double writeMs = msSince(t);

    std::printf("rendered    %s -> %s (%ux%u, view %s, %s)\n", options.level.c_str(),
                options.output.c_str(), options.width, options.height, options.view.c_str(),
                context.deviceName().c_str());
    const render::RenderStats& stats = renderer.stats();
    // Probes exist only after an MRT relight of a level with objects (the plan skips them
    // otherwise): say so where the image would lack them.
    const bool wantProbes = !level->objects.empty() || *view == render::ViewMode::Probes;
    std::printf("drawn       %d triangles, %d objects, %d probe spheres%s\n", stats.triangles,
                stats.objectsDrawn, stats.probesDrawn,
                wantProbes && !(*lighting)->probes
                    ? " (no probes: they follow an MRT relight of a level with objects)"
                    : "");
    if (*view == render::ViewMode::Error)
        std::printf("error scale 0 .. %.4g W/m^2 (legend, bottom left: blue 0, red max)\n",
                    renderer.stats().errorScale);
    std::printf(
        "timings ms  relight %.1f reference %.1f vulkan %.1f render %.1f write %.1f total %.1f\n",
        relightMs, referenceMs, setupMs, renderMs, writeMs, msSince(start));
    if (context.validationMessageCount() > 0)
        return fail(kExitRuntime, std::to_string(context.validationMessageCount()) +
                                      " Vulkan validation messages");
    return kExitOk;
}

} // namespace mrt::cli
