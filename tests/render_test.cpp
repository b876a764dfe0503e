// Offscreen render tests under the Vulkan validation layer (ctest sets VK_INSTANCE_LAYERS):
// every test requires zero validation messages. PNGs land in the build tree
// (build/test_output/render/) for a person to look at.
#include "Camera.h"
#include "LightCulling.h"
#include "OffscreenTarget.h"
#include "PngFile.h"
#include "Renderer.h"
#include "VulkanContext.h"

#include "TestLevels.h"

#include "mrt/level/LevelIO.h"
#include "mrt/runtime/Relighter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace {

using namespace mrt;
using namespace mrt::render;

constexpr std::uint32_t kSize = 256;

std::string outputPath(const std::string& name) {
    const std::string dir = std::string(MRT_OUTPUT_DIR) + "/render";
    std::filesystem::create_directories(dir);
    return dir + "/" + name;
}

/// Light a level with the reference solve (deterministic, needs no module cache).
LitLevel lightLevel(const Level& level, int resolution = 8) {
    Relighter relighter;
    RelightSettings settings;
    settings.method = RelightMethod::Reference;
    settings.resolution = resolution;
    auto lighting = relighter.relight(level, settings);
    EXPECT_TRUE(lighting.ok()) << lighting.error();
    return {std::make_shared<const Level>(level), *lighting, nullptr};
}

/// A Vulkan context with validation, an offscreen target and a renderer.
struct Gpu {
    VulkanContext context{[] {
        VulkanContextOptions o;
        o.validation = true;
        return o;
    }()};
    OffscreenTarget target{context, kSize, kSize};
    Renderer renderer{context, target.renderPass()};
};

RenderScene sceneFor(const LitLevel& lit, ViewMode view) {
    RenderScene scene;
    scene.level = lit.level.get();
    scene.lit = lit;
    scene.resolution = lit.lighting->mesh->resolution();
    scene.view = view;
    scene.showGrid = false;
    scene.showGizmos = false;
    return scene;
}

/// Straight down onto the level's floor from far away with a narrow field of view (nearly
/// orthographic): every floor point is visible, walls project to thin lines and ceilings are
/// culled.
Camera topDown(const Level& level) {
    LevelGeometry g(level, 1);
    const glm::vec3 c = 0.5f * (g.boundsMin() + g.boundsMax());
    const float extent =
        std::max(g.boundsMax().x - g.boundsMin().x, g.boundsMax().z - g.boundsMin().z);
    const float distance = 300.0f;
    Camera camera({c.x, distance, c.z + 0.001f}, {c.x, 0.0f, c.z});
    camera.setFovY(2.0f * std::atan(0.55f * extent / distance));
    return camera;
}

Image render(Gpu& gpu, const RenderScene& scene, const std::string& png) {
    Image image{int(kSize), int(kSize), gpu.target.render(gpu.renderer, scene)};
    EXPECT_TRUE(writePng(outputPath(png), image).ok());
    return image;
}

const std::uint8_t* pixel(const Image& image, glm::vec2 p) {
    const int x = std::clamp(int(p.x), 0, image.width - 1),
              y = std::clamp(int(p.y), 0, image.height - 1);
    return &image.rgba[(std::size_t(y) * image.width + x) * 4];
}

double luma(const std::uint8_t* px) {
    return 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2];
}

/// The lighting vertex nearest to a floor point (floor vertices face +Y).
int nearestFloorVertex(const LevelMesh& mesh, const Vec3& p) {
    int best = -1;
    double bestD = 1e30;
    for (int i = 0; i < static_cast<int>(mesh.vertices().size()); ++i) {
        const LevelVertex& v = mesh.vertices()[i];
        if (v.group != SurfaceGroup::Floor)
            continue;
        const double d = dot(v.position - p, v.position - p);
        if (d < bestD)
            bestD = d, best = i;
    }
    return best;
}

/// What level.frag shows for radiance L: ACES fit, then sRGB, in 0..255.
double displayValue(double radiance) {
    const double x = radiance;
    const double t = std::clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
    const double s = t <= 0.0031308 ? 12.92 * t : 1.055 * std::pow(t, 1 / 2.4) - 0.055;
    return 255.0 * s;
}

TEST(Render, DefaultLevelRendersEveryViewWithoutValidationMessages) {
    auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/default.json");
    ASSERT_TRUE(level.ok()) << level.error();
    LitLevel lit = lightLevel(*level);
    lit.reference = lit.lighting; // the error view of the reference against itself: all zero
    Gpu gpu;
    ASSERT_TRUE(gpu.context.hasDebugMessenger()) << "validation layer missing";
    for (ViewMode view : kAllViewModes) {
        RenderScene scene = sceneFor(lit, view);
        scene.showGrid = scene.showGizmos = true;
        scene.camera.frame(gpu.renderer.geometry().boundsMin(), gpu.renderer.geometry().boundsMax(),
                           1.0f);
        if (view == ViewMode::Full) // frame() needs the geometry, which the first prepare builds
            gpu.target.render(gpu.renderer, scene),
                scene.camera.frame(gpu.renderer.geometry().boundsMin(),
                                   gpu.renderer.geometry().boundsMax(), 1.0f);
        const Image image =
            render(gpu, scene, std::string("default_") + viewModeName(view) + ".png");
        // Not blank: some pixels differ from the background.
        int covered = 0;
        for (int i = 0; i < image.width * image.height; ++i)
            covered += std::abs(int(image.rgba[i * 4 + 1]) - int(image.rgba[1])) > 8;
        EXPECT_GT(covered, image.width * image.height / 10) << viewModeName(view);
    }
    EXPECT_EQ(gpu.context.validationMessageCount(), 0);
}

TEST(Render, LitCellIsBrighterThanADarkOneByThePredictedMargin) {
    auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/default.json");
    ASSERT_TRUE(level.ok()) << level.error();
    const LitLevel lit = lightLevel(*level);
    const LevelMesh& mesh = *lit.lighting->mesh;
    Gpu gpu;
    RenderScene scene = sceneFor(lit, ViewMode::Full);
    scene.camera = topDown(*level);
    const Image image = render(gpu, scene, "default_topdown_full.png");

    // Predict each cell's floor-centre pixel from the solver's vertex values: direct is per
    // pixel with the same formula and indirect interpolates to the vertex value there, so
    // the prediction differs from the render only by shadow-map filtering and 8-bit rounding.
    const double s = level->cellSize;
    int litCell = -1, darkCell = -1;
    double litValue = -1, darkValue = 1e30;
    std::vector<double> predicted(level->cells.size());
    for (int c = 0; c < static_cast<int>(level->cells.size()); ++c) {
        const Vec3 centre{(level->cells[c].x + 0.5) * s, 0.0, (level->cells[c].z + 0.5) * s};
        const int v = nearestFloorVertex(mesh, centre);
        const LevelVertex& vx = mesh.vertices()[v];
        const Vec3 radiance =
            vx.albedo * (lit.lighting->direct[v] + lit.lighting->indirect[v]) / 3.14159265;
        predicted[c] = 0.2126 * displayValue(radiance.x) + 0.7152 * displayValue(radiance.y) +
                       0.0722 * displayValue(radiance.z);
        if (predicted[c] > litValue)
            litValue = predicted[c], litCell = c;
        if (predicted[c] < darkValue)
            darkValue = predicted[c], darkCell = c;
    }
    ASSERT_GE(litCell, 0);
    auto rendered = [&](int c) {
        const glm::vec3 centre((level->cells[c].x + 0.5f) * s, 0.0f,
                               (level->cells[c].z + 0.5f) * s);
        return luma(pixel(image, *scene.camera.project(centre, image.width, image.height)));
    };
    const double litPixel = rendered(litCell), darkPixel = rendered(darkCell);
    // The predicted contrast is large (a light overhead vs indirect light only) ...
    EXPECT_GT(litValue - darkValue, 60.0);
    // ... and the render keeps at least 80% of it; each value is within 8 levels of its prediction.
    EXPECT_GT(litPixel - darkPixel, 0.8 * (litValue - darkValue))
        << "lit " << litPixel << " (predicted " << litValue << "), dark " << darkPixel
        << " (predicted " << darkValue << ")";
    EXPECT_NEAR(litPixel, litValue, 8.0);
    EXPECT_NEAR(darkPixel, darkValue, 8.0);
    EXPECT_EQ(gpu.context.validationMessageCount(), 0);
}

TEST(Render, PerPixelShadowsAgreeWithTheSolversShadowRays) {
    // Direct-only view from above: at every floor vertex whose 3x3 neighbourhood is wholly
    // lit or wholly in shadow by the solver's Embree shadow rays (away from shadow edges,
    // where the shadow map's filtering legitimately differs), the pixel must show what the
    // vertex value predicts: black in shadow, the tone-mapped direct light where lit.
    auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/default.json");
    ASSERT_TRUE(level.ok()) << level.error();
    const LitLevel lit = lightLevel(*level);
    const LevelMesh& mesh = *lit.lighting->mesh;
    Gpu gpu;
    RenderScene scene = sceneFor(lit, ViewMode::Direct);
    scene.camera = topDown(*level);
    const Image image = render(gpu, scene, "default_topdown_direct.png");
    const int n = mesh.resolution(), t = n + 1;
    int shadowed = 0, litCount = 0, bad = 0;
    for (int c = 0; c < mesh.cellCount(); ++c) {
        const ModuleMesh& module = mesh.moduleMesh(level->cells[c].module);
        const int first = mesh.cellFirstVertex(c) + module.faces()[0].firstVertex; // the floor
        for (int j = 1; j < n; ++j)
            for (int i = 1; i < n; ++i) {
                int zeros = 0;
                for (int dj = -1; dj <= 1; ++dj)
                    for (int di = -1; di <= 1; ++di)
                        zeros += mean(lit.lighting->direct[first + (j + dj) * t + i + di]) == 0;
                if (zeros != 0 && zeros != 9)
                    continue;
                const int v = first + j * t + i;
                const LevelVertex& vx = mesh.vertices()[v];
                const Vec3 radiance = vx.albedo * lit.lighting->direct[v] / 3.14159265;
                const double predicted = 0.2126 * displayValue(radiance.x) +
                                         0.7152 * displayValue(radiance.y) +
                                         0.0722 * displayValue(radiance.z);
                const auto px = scene.camera.project(
                    {float(vx.position.x), 0.0f, float(vx.position.z)}, image.width, image.height);
                const double got = luma(pixel(image, *px));
                const bool ok =
                    zeros == 9 ? got <= 2.0 : std::abs(got - predicted) <= 4.0 + 0.12 * predicted;
                bad += !ok;
                (zeros == 9 ? shadowed : litCount)++;
                EXPECT_TRUE(ok) << "cell " << c << " vertex " << i << "," << j << ": pixel " << got
                                << ", predicted " << predicted
                                << (zeros == 9 ? " (in shadow)" : "");
                if (bad > 10)
                    return;
            }
    }
    EXPECT_GT(shadowed, 50);
    EXPECT_GT(litCount, 100);
    EXPECT_EQ(gpu.context.validationMessageCount(), 0);
}

TEST(Render, IndirectOnlyImageIsNonZeroExactlyWhereTheSolverSays) {
    // Two closed rooms: one with a light, one sealed and dark (exactly zero indirect).
    Level level = test::closedRoom(0.6);
    level.cells.push_back(test::cell(0, 2, ModuleType::DeadEnd, 90));
    level.cells.push_back(test::cell(1, 2, ModuleType::DeadEnd, 270));
    const LitLevel lit = lightLevel(level);
    const LevelMesh& mesh = *lit.lighting->mesh;
    Gpu gpu;
    RenderScene scene = sceneFor(lit, ViewMode::Indirect);
    scene.camera = topDown(level);
    const Image image = render(gpu, scene, "two_rooms_indirect.png");
    RenderScene full = scene;
    full.view = ViewMode::Full;
    render(gpu, full, "two_rooms_full.png");

    int checkedLit = 0, checkedDark = 0;
    for (const Cell& c : level.cells)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) {
                const Vec3 p{(c.x + (i + 0.5) / 8.0) * level.cellSize, 0.0,
                             (c.z + (j + 0.5) / 8.0) * level.cellSize};
                const int v = nearestFloorVertex(mesh, p);
                const bool solverLit = mean(lit.lighting->indirect[v]) > 0;
                const auto px =
                    scene.camera.project(glm::vec3(p.x, p.y, p.z), image.width, image.height);
                const std::uint8_t* rgb = pixel(image, *px);
                const int sum = rgb[0] + rgb[1] + rgb[2];
                if (solverLit) {
                    EXPECT_GT(sum, 0) << "cell " << c.x << "," << c.z;
                    ++checkedLit;
                } else {
                    EXPECT_EQ(sum, 0) << "cell " << c.x << "," << c.z;
                    ++checkedDark;
                }
            }
    EXPECT_EQ(checkedLit, 128);
    EXPECT_EQ(checkedDark, 128);
    EXPECT_EQ(gpu.context.validationMessageCount(), 0);
}

TEST(Render, IndirectLightIsContinuousAcrossAModuleBoundary) {
    // The two cells of the closed room share the floor edge x = 4: pixels on either side of
    // it must match (coincident GI vertices are averaged before interpolation).
    const Level level = test::closedRoom(0.6);
    const LitLevel lit = lightLevel(level);
    Gpu gpu;
    RenderScene scene = sceneFor(lit, ViewMode::Indirect);
    scene.camera = topDown(level);
    const Image image = render(gpu, scene, "closed_room_indirect.png");
    double worst = 0;
    for (int k = 1; k < 16; ++k) {
        const float z = level.cellSize * k / 16.0f;
        const auto a = scene.camera.project({4.0f - 0.06f, 0.0f, z}, image.width, image.height);
        const auto b = scene.camera.project({4.0f + 0.06f, 0.0f, z}, image.width, image.height);
        worst = std::max(worst, std::abs(luma(pixel(image, *a)) - luma(pixel(image, *b))));
    }
    EXPECT_LT(worst, 3.0);
    EXPECT_EQ(gpu.context.validationMessageCount(), 0);
}

TEST(Render, LightCullingNeverDropsALightTheSolverSeesArrive) {
    // Per cell, the fragment shader loops only over the lights LightCulling lets through.
    // Wherever the solver's direct light (Embree shadow rays) from one light is non-zero in a
    // cell, that light's bit must be set; on maze8 most bits are clear (the culling pays).
    auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/maze8.json");
    ASSERT_TRUE(level.ok()) << level.error();
    LightCulling culling;
    culling.update(*level, true);
    const LevelMesh mesh(*level, 4);
    const RayScene scene(mesh);
    int setBits = 0, pairs = 0;
    for (int l = 0; l < static_cast<int>(level->lights.size()); ++l) {
        const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, {level->lights[l]});
        for (int c = 0; c < mesh.cellCount(); ++c) {
            double sum = 0;
            for (int v = mesh.cellFirstVertex(c); v < mesh.cellFirstVertex(c + 1); ++v)
                sum += mean(direct[v]);
            if (sum > 0) {
                EXPECT_TRUE(culling.reaches(l, c)) << "light " << l << " cell " << c;
            }
            setBits += culling.reaches(l, c);
            ++pairs;
        }
    }
    EXPECT_LT(setBits, pairs / 2);
}

} // namespace
