// Offscreen render tests under the Vulkan validation layer (ctest sets VK_INSTANCE_LAYERS):
// every test requires zero validation messages. PNGs land in the build tree
// (build/test_output/render/) for a person to look at.
#include "Camera.h"
#include "LightCulling.h"
#include "ObjectInstances.h"
#include "OffscreenTarget.h"
#include "PngFile.h"
#include "Renderer.h"
#include "SphereMesh.h"
#include "VulkanContext.h"

#include "TestLevels.h"

#include "mrt/level/LevelIO.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/Relighter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <unistd.h>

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

TEST(Render, PixelsUnderOpaquePanelsAreNotShadedAndTheRestIsTheSameImage) {
    // The editor passes the rectangles its opaque panels cover; the level is not shaded there
    // (the panels hide it), and every other pixel is what a render without them gives.
    auto level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/default.json");
    ASSERT_TRUE(level.ok()) << level.error();
    const LitLevel lit = lightLevel(*level);
    Gpu gpu;
    RenderScene scene = sceneFor(lit, ViewMode::Full);
    gpu.target.render(gpu.renderer, scene); // builds the geometry frame() reads
    scene.camera.frame(gpu.renderer.geometry().boundsMin(), gpu.renderer.geometry().boundsMax(),
                       1.0f);
    const Image open = render(gpu, scene, "covered_none.png");
    const int n = int(kSize);
    const PixelRect panels[] = {{n / 8, n / 4, n / 3, n / 2}, {n - n / 4, -10, n, n / 3}};
    scene.covered.assign(std::begin(panels), std::end(panels));
    const Image covered = render(gpu, scene, "covered_panels.png");
    auto inside = [&](int x, int y) {
        for (const PixelRect& r : panels)
            if (x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height)
                return true;
        return false;
    };
    const std::uint8_t* background = &open.rgba[0]; // the corner shows no level
    int hiddenLevelPixels = 0, differentOutside = 0, shadedInside = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const std::size_t i = (std::size_t(y) * n + x) * 4;
            const bool same = std::equal(&open.rgba[i], &open.rgba[i] + 4, &covered.rgba[i]);
            const bool isBackground = std::equal(background, background + 4, &covered.rgba[i]);
            if (!inside(x, y)) {
                differentOutside += !same;
            } else {
                shadedInside += !isBackground;
                hiddenLevelPixels += !std::equal(background, background + 4, &open.rgba[i]);
            }
        }
    EXPECT_GT(hiddenLevelPixels, n * n / 50); // the panels do cover some of the level
    EXPECT_EQ(shadedInside, 0);
    EXPECT_EQ(differentOutside, 0);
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

// --- Dynamic objects and light probes --------------------------------------------------------

/// A module cache folder of this test program, removed when it ends: probes exist only after
/// an MRT relight, which needs the per-module operators.
std::string testCacheDir() {
    namespace fs = std::filesystem;
    static const std::string dir =
        (fs::temp_directory_path() / ("mrt-render-test-cache-" + std::to_string(getpid())))
            .string();
    static const struct Cleanup {
        ~Cleanup() {
            std::error_code ec;
            fs::remove_all(dir, ec);
        }
    } cleanup;
    return dir;
}

/// Light a level with MRT at resolution 4 (a small cache to build), which fills the probes.
LitLevel lightLevelMrt(const Level& level) {
    Relighter relighter;
    RelightSettings settings;
    settings.method = RelightMethod::Mrt;
    settings.resolution = 4;
    settings.cacheDir = testCacheDir();
    auto lighting = relighter.relight(level, settings);
    EXPECT_TRUE(lighting.ok()) << lighting.error();
    return {std::make_shared<const Level>(level), *lighting, nullptr};
}

/// An L of three cells lit in the first: dead end (0,0) open to +x, corner (1,0) open to -x
/// and +z, dead end (1,1) open to -z. Sphere 0 sits in the light's cell; sphere 1 is around
/// the corner, where no straight line from the light arrives (a line from (1.5, 1.5) into
/// cell (1,1) that clears the wall at z = 4 in x < 4 needs slope dz/dx < 1; every point of
/// sphere 1's footprint is at slope >= 1.25), so it sees only light bounced off the walls.
Level cornerLevelWithSpheres() {
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::DeadEnd, 90),
                                      test::cell(1, 0, ModuleType::Corner, 180),
                                      test::cell(1, 1, ModuleType::DeadEnd, 0)},
                                     0.6);
    level.lights.push_back(test::pointLight({1.5, 2.6, 1.5}, {10, 10, 10}));
    Object nearLight;
    nearLight.position = {2.4, 1.2, 2.4};
    nearLight.radius = 0.5;
    Object aroundCorner;
    aroundCorner.position = {5.0, 1.0, 7.0};
    aroundCorner.radius = 0.5;
    level.objects = {nearLight, aroundCorner};
    return level;
}

/// Where the ray through the centre of pixel (x, y) first meets the sphere (centre c, radius
/// r): the world point, or nothing when it misses.
std::optional<glm::vec3> sphereHit(const Camera& camera, int x, int y, int width, int height,
                                   const glm::vec3& c, float r) {
    glm::vec3 o, d;
    camera.rayThrough(float(x) + 0.5f, float(y) + 0.5f, width, height, o, d);
    // From the ray's closest approach to the centre: b^2 - (|oc|^2 - r^2) would cancel
    // catastrophically in float with the camera 300 m away.
    const glm::vec3 oc = o - c;
    const float b = glm::dot(oc, d);
    const glm::vec3 perpendicular = oc - b * d;
    const float disc = r * r - glm::dot(perpendicular, perpendicular);
    if (disc < 0)
        return std::nullopt;
    return o + d * (-b - std::sqrt(disc));
}

/// Display luma (0..255) of linear RGB radiance, as level.frag / object.frag encode it.
double displayLuma(const Vec3& radiance) {
    return 0.2126 * displayValue(radiance.x) + 0.7152 * displayValue(radiance.y) +
           0.0722 * displayValue(radiance.z);
}

/// Direct irradiance at p facing n from the level's point lights, unshadowed: the formula of
/// lighting.glsl (and core's DirectLight), I cos / max(r^2, r_min^2).
Vec3 unshadowedDirect(const Level& level, int resolution, const Vec3& p, const Vec3& n) {
    const double rMin = minLightDistance(level.cellSize, resolution);
    Vec3 sum;
    for (const Light& l : level.lights) {
        const Vec3 toLight = l.position - p;
        const double r2 = dot(toLight, toLight);
        const double cosTheta = dot(n, toLight) / std::sqrt(r2);
        if (cosTheta > 0)
            sum += l.intensity * (cosTheta / std::max(r2, rMin * rMin));
    }
    return sum;
}

TEST(RenderObjects, IcosphereIsClosedAndWoundOutwards) {
    // Back-face culling keeps counter-clockwise triangles seen from outside: every triangle's
    // geometric normal must point away from the centre, every vertex lie on the unit sphere.
    for (int s : {1, 2}) {
        const SphereMesh mesh = icosphere(s);
        EXPECT_EQ(mesh.indices.size(), 3u * 20u * (1u << (2 * s)));
        EXPECT_EQ(mesh.vertices.size(), 10u * (1u << (2 * s)) + 2u); // Euler: V = F / 2 + 2
        for (const ObjectVertex& v : mesh.vertices)
            EXPECT_NEAR(glm::length(glm::vec3(v.position[0], v.position[1], v.position[2])), 1.0f,
                        1e-6f);
        for (std::size_t t = 0; t < mesh.indices.size(); t += 3) {
            glm::vec3 p[3];
            for (int k = 0; k < 3; ++k) {
                const float* q = mesh.vertices[mesh.indices[t + k]].position;
                p[k] = glm::vec3(q[0], q[1], q[2]);
            }
            const glm::vec3 normal = glm::cross(p[1] - p[0], p[2] - p[0]);
            EXPECT_GT(glm::dot(normal, p[0] + p[1] + p[2]), 0.0f) << "triangle " << t / 3;
        }
    }
}

TEST(RenderObjects, AlbedoAndLightMaskOfASphere) {
    Object o;
    EXPECT_EQ(objectAlbedo(o), glm::vec3(kDefaultObjectAlbedo));
    o.extra["albedo"] = Json::array({0.2, 0.5, 1.5});
    EXPECT_EQ(objectAlbedo(o), glm::vec3(0.2f, 0.5f, 1.0f)); // clamped to 1
    o.extra["albedo"] = "red";
    EXPECT_EQ(objectAlbedo(o), glm::vec3(kDefaultObjectAlbedo));

    // In the corner level the light is inside cell 0: a sphere wholly in that cell needs no
    // shadow lookup (home bit), one around the corner does; outside every cell: all lights.
    const Level level = cornerLevelWithSpheres();
    LightCulling culling;
    culling.update(level, true);
    const auto& masks = culling.cellMasks();
    EXPECT_EQ(sphereLightMask(level, masks, level.objects[0].position, 0.5, 1), 0x10001u);
    EXPECT_EQ(sphereLightMask(level, masks, level.objects[1].position, 0.5, 1), 0x1u);
    EXPECT_EQ(sphereLightMask(level, masks, {3.8, 1.0, 2.0}, 0.5, 1), 0x1u); // spans 2 cells
    EXPECT_EQ(sphereLightMask(level, masks, {-5.0, 1.0, 2.0}, 0.5, 1), 0x1u);
}

/// Call fn(x, y, p, n) for every pixel showing the sphere (centre c, radius r) with the point
/// p and true normal n under the pixel centre, except near the silhouette (n more than 70
/// degrees from the view), where the inscribed mesh and the true sphere cover different
/// pixels.
void forEachSpherePixel(const Image& image, const Camera& camera, const Vec3& centre, double r,
                        const std::function<void(int, int, const Vec3&, const Vec3&)>& fn) {
    const glm::vec3 c(centre.x, centre.y, centre.z);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const auto hit = sphereHit(camera, x, y, image.width, image.height, c, float(r));
            if (!hit)
                continue;
            const glm::vec3 ng = glm::normalize(*hit - c);
            const glm::vec3 toEye = glm::normalize(camera.position() - *hit);
            if (glm::dot(ng, toEye) < std::cos(glm::radians(70.0f)))
                continue;
            fn(x, y, Vec3{hit->x, hit->y, hit->z}, Vec3{ng.x, ng.y, ng.z});
        }
}

/// What object.frag shows for a grey diffuse sphere with probe SH `sh` and direct irradiance
/// `direct` at normal n: L = albedo / pi * (E_direct + max(E_sh(n), 0)), as display luma.
double predictedSphere(const Sh9Rgb& sh, const Vec3& n, const Vec3& direct) {
    const Vec3 e = shIrradiance(sh, n);
    const Vec3 irradiance =
        Vec3{std::max(e.x, 0.0), std::max(e.y, 0.0), std::max(e.z, 0.0)} + direct;
    return displayLuma(irradiance * (kDefaultObjectAlbedo / 3.14159265));
}

/// Tolerance of a sphere pixel against predictedSphere(), display levels: 8-bit rounding
/// (0.5), plus the mesh: 320 flat triangles whose interpolated normal, at the point the ray
/// meets them, is a degree or two off the true sphere's, which moves the lighting by a percent
/// or so; 1.5 + 2% covers both (measured worst on lavapipe: 2.3 levels at ~150, i.e.
/// 0.5 + 1.2%).
double sphereTolerance(double predicted) {
    return 1.5 + 0.02 * predicted;
}

TEST(RenderObjects, SpheresAreLitByDirectLightAndProbesPerPixel) {
    const Level level = cornerLevelWithSpheres();
    const LitLevel lit = lightLevelMrt(level);
    ASSERT_TRUE(lit.lighting->probes) << "an MRT relight of a level with objects has probes";
    const LightProbes& probes = *lit.lighting->probes;
    const LevelMesh& mesh = *lit.lighting->mesh;
    const int resolution = mesh.resolution();
    // Precondition: the floor under sphere 1 gets no direct light (it is around the corner).
    const Vec3 c1 = level.objects[1].position;
    EXPECT_EQ(mean(lit.lighting->direct[nearestFloorVertex(mesh, {c1.x, 0.0, c1.z})]), 0.0);

    Gpu gpu;
    RenderScene scene = sceneFor(lit, ViewMode::Full);
    scene.camera = topDown(level);
    const Image full = render(gpu, scene, "corner_spheres_full.png");
    scene.view = ViewMode::Direct;
    const Image direct = render(gpu, scene, "corner_spheres_direct.png");
    scene.view = ViewMode::Indirect;
    render(gpu, scene, "corner_spheres_indirect.png");

    // Every pixel of each sphere against the prediction from its probe SH (looked up at its
    // centre) and the light: sphere 0 is in the light's own cell (nothing can shadow it),
    // sphere 1 is wholly in shadow, so it shows the probes' light only.
    struct Side {
        double sum = 0;
        int count = 0;
        double mean() const { return count ? sum / count : 0; }
    };
    Side towardsLight, awayFromLight;
    int checked[2] = {0, 0}, bad = 0;
    for (int object = 0; object < 2; ++object) {
        const Object& o = level.objects[object];
        const Sh9Rgb sh = *probes.shAt(o.position);
        forEachSpherePixel(
            full, scene.camera, o.position, o.radius,
            [&](int x, int y, const Vec3& p, const Vec3& n) {
                const Vec3 e = object == 0 ? unshadowedDirect(level, resolution, p, n) : Vec3{};
                const double predicted = predictedSphere(sh, n, e);
                const double got = luma(pixel(full, {float(x), float(y)}));
                const bool ok = std::abs(got - predicted) <= sphereTolerance(predicted);
                if (!ok && ++bad <= 10)
                    ADD_FAILURE() << "sphere " << object << " pixel " << x << "," << y << ": "
                                  << got << ", predicted " << predicted;
                ++checked[object];
                // The direct view: sphere 1 shadowed black everywhere (the shadow maps apply to
                // objects as to walls).
                if (object == 1) {
                    EXPECT_LE(luma(pixel(direct, {float(x), float(y)})), 1.0)
                        << "sphere 1 pixel " << x << "," << y;
                }
                const Vec3 toLight = level.lights[0].position - p;
                const double cosTheta = dot(n, toLight) / std::sqrt(dot(toLight, toLight));
                if (object == 0 && cosTheta > 0.5)
                    towardsLight.sum += got, ++towardsLight.count;
                else if (object == 0 && cosTheta < -0.2)
                    awayFromLight.sum += got, ++awayFromLight.count;
            });
    }
    EXPECT_EQ(bad, 0);
    // Both spheres cover many pixels (about 28 across at this zoom; ~590 checked each).
    EXPECT_GT(checked[0], 300);
    EXPECT_GT(checked[1], 300);
    // The side facing the light is much brighter than the far side, which the probes still
    // light (indirect light from the bright walls around it). Measured: ~235 vs ~161.
    ASSERT_GT(towardsLight.count, 5);
    ASSERT_GT(awayFromLight.count, 5);
    EXPECT_GT(towardsLight.mean(), awayFromLight.mean() + 40.0)
        << towardsLight.mean() << " vs " << awayFromLight.mean();
    EXPECT_GT(awayFromLight.mean(), 30.0);
    EXPECT_EQ(gpu.context.validationMessageCount(), 0);
}

TEST(RenderObjects, AMovedObjectIsRelitFromTheProbesAtOnce) {
    // The editor moves an object and draws the next frame before any relight: the renderer
    // looks the SH up where the object is now, in the probes it has. Sphere 1 moves out of
    // the dark cell into the corner cell, which the light sees; the indirect view isolates
    // the probe term.
    const Level level = cornerLevelWithSpheres();
    const LitLevel lit = lightLevelMrt(level);
    ASSERT_TRUE(lit.lighting->probes);
    const LightProbes& probes = *lit.lighting->probes;
    Level moved = level;
    moved.objects[1].position = {6.5, 1.5, 2.0};
    Gpu gpu;
    RenderScene scene = sceneFor(lit, ViewMode::Indirect);
    scene.level = &moved; // the lighting is still that of `level`
    scene.camera = topDown(level);
    const Image image = render(gpu, scene, "corner_sphere_moved_indirect.png");
    const Sh9Rgb before = *probes.shAt(level.objects[1].position);
    const Sh9Rgb after = *probes.shAt(moved.objects[1].position);
    int checked = 0, bad = 0, differs = 0;
    const auto check = [&](int x, int y, const Vec3&, const Vec3& n) {
        const double predicted = predictedSphere(after, n, {});
        const double got = luma(pixel(image, {float(x), float(y)}));
        const bool ok = std::abs(got - predicted) <= sphereTolerance(predicted);
        if (!ok && ++bad <= 10)
            ADD_FAILURE() << "pixel " << x << "," << y << ": " << got << ", predicted "
                          << predicted;
        // The old position's SH would show clearly different values (the test can fail).
        differs += std::abs(predictedSphere(before, n, {}) - predicted) > 10.0;
        ++checked;
    };
    forEachSpherePixel(image, scene.camera, moved.objects[1].position, moved.objects[1].radius,
                       check);
    EXPECT_EQ(bad, 0);
    EXPECT_GT(checked, 300);
    EXPECT_GT(differs, checked / 2);
    EXPECT_EQ(gpu.context.validationMessageCount(), 0);
}

TEST(RenderObjects, ProbesViewDrawsEveryProbeLitByItsOwnSh) {
    const Level level = cornerLevelWithSpheres();
    const LitLevel lit = lightLevelMrt(level);
    ASSERT_TRUE(lit.lighting->probes);
    const LightProbes& probes = *lit.lighting->probes;
    Gpu gpu;
    RenderScene scene = sceneFor(lit, ViewMode::Probes);
    scene.camera = topDown(level);
    const Image image = render(gpu, scene, "corner_probes.png");
    EXPECT_EQ(gpu.renderer.stats().probesDrawn, probes.probeCount());
    EXPECT_EQ(gpu.renderer.stats().objectsDrawn, 2);

    // From straight above, each column's top probe is in view unless a sphere object covers
    // it. At the pixel under its centre the probe sphere shows E(n) / pi of its own SH (white
    // albedo, no direct light) for the normal under that pixel. Tolerance: 8-bit rounding
    // plus the coarser 80-triangle mesh (normals a few degrees off): 1.5 + 3% (measured worst
    // on lavapipe: 2.0 levels at ~100).
    double topY = -1e30;
    for (int i = 0; i < probes.probeCount(); ++i)
        topY = std::max(topY, probes.probePosition(i).y);
    int checked = 0, bad = 0;
    for (int i = 0; i < probes.probeCount(); ++i) {
        const Vec3 q = probes.probePosition(i);
        if (q.y < topY - 1e-9)
            continue;
        bool covered = false;
        for (const Object& o : level.objects)
            covered |= std::hypot(q.x - o.position.x, q.z - o.position.z) < o.radius + 0.2;
        if (covered)
            continue;
        const glm::vec3 c(q.x, q.y, q.z);
        const auto px = scene.camera.project(c, image.width, image.height);
        ASSERT_TRUE(px);
        const int x = int(px->x), y = int(px->y);
        const auto hit =
            sphereHit(scene.camera, x, y, image.width, image.height, c, kProbeSphereRadius);
        ASSERT_TRUE(hit) << "probe " << i << " at " << q.x << "," << q.y << "," << q.z;
        const glm::vec3 ng = glm::normalize(*hit - c);
        const Vec3 e = shIrradiance(probes.sh(i), {ng.x, ng.y, ng.z});
        const double predicted = displayLuma(
            Vec3{std::max(e.x, 0.0), std::max(e.y, 0.0), std::max(e.z, 0.0)} / 3.14159265);
        const double got = luma(pixel(image, *px));
        EXPECT_GT(got, 0.0) << "probe " << i << " is black";
        const bool ok = std::abs(got - predicted) <= 1.5 + 0.03 * predicted;
        bad += !ok;
        EXPECT_TRUE(ok) << "probe " << i << " at pixel " << x << "," << y << ": " << got
                        << ", predicted " << predicted;
        if (bad > 10)
            return;
        ++checked;
    }
    // 3 cells x grid^2 top probes, less the few under the two spheres.
    EXPECT_GE(checked, 3 * probes.grid() * probes.grid() * 3 / 4);
    // The full view of the same scene draws no probe spheres.
    scene.view = ViewMode::Full;
    render(gpu, scene, "corner_full.png");
    EXPECT_EQ(gpu.renderer.stats().probesDrawn, 0);
    EXPECT_EQ(gpu.context.validationMessageCount(), 0);
}

} // namespace
