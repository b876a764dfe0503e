#include "mrt/runtime/SurfaceQuery.h"

#include "TestLevels.h"

#include <gtest/gtest.h>

#include <random>

namespace mrt {
namespace {

using test::cell;

/// A field that is affine in world position: bilinear interpolation over any face's vertex
/// grid reproduces it exactly, so every query has an exact answer.
Vec3 field(const Vec3& p) {
    return {1 + 0.5 * p.x - 0.25 * p.y + 0.125 * p.z, 2 - p.x + 3 * p.z, 0.3 * p.y};
}

std::vector<Vec3> sampled(const LevelMesh& mesh) {
    std::vector<Vec3> values;
    for (const LevelVertex& v : mesh.vertices())
        values.push_back(field(v.position));
    return values;
}

/// Every module type at every rotation, so each face orientation and winding is queried.
Level everyPlacement() {
    Level level;
    int x = 0;
    for (ModuleType type : kAllModuleTypes)
        for (int rotation = 0; rotation < 360; rotation += 90)
            level.cells.push_back(cell(x++, 3, type, rotation));
    return level;
}

TEST(SurfaceQuery, ReproducesAnAffineFieldOnEveryFace) {
    const Level level = everyPlacement();
    for (int resolution : {1, 3, 8}) {
        SCOPED_TRACE("resolution " + std::to_string(resolution));
        const LevelMesh mesh(level, resolution);
        const std::vector<Vec3> values = sampled(mesh);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(0, 1);
        int queried = 0;
        for (int c = 0; c < mesh.cellCount(); ++c) {
            const ModuleMesh& module = mesh.moduleMesh(level.cells[c].module);
            for (const ModuleFace& face : module.faces()) {
                const ModulePlacement& placement = mesh.placement(c);
                const Vec3 normal = placement.worldFromModuleDirection(face.rect.normal());
                for (int k = 0; k < 4; ++k) {
                    const double s = mesh.cellSize();
                    const Vec3 point =
                        placement.worldFromModulePoint(face.rect.point(s * u(rng), s * u(rng)));
                    Result<Vec3> v = surfaceValue(mesh, values, point, normal * 2.0);
                    ASSERT_TRUE(v.ok()) << v.error();
                    const Vec3 expected = field(point);
                    for (int i = 0; i < 3; ++i)
                        EXPECT_NEAR((*v)[i], expected[i], 1e-12 * (1 + std::abs(expected[i])));
                    ++queried;
                }
            }
        }
        EXPECT_EQ(queried, 4 * 4 * (5 + 4 + 4 + 3 + 2));
    }
}

TEST(SurfaceQuery, AVertexGivesItsOwnValueAndTheWeightsSumToOne) {
    const Level level = test::closedRoom(0.5);
    const LevelMesh mesh(level, 8);
    std::vector<Vec3> values(mesh.vertices().size());
    for (std::size_t i = 0; i < values.size(); ++i)
        values[i] = Vec3(static_cast<double>(i), 0, 0); // not smooth at all
    for (int i : {0, 40, 80, 100, 404, 500}) {
        const LevelVertex& v = mesh.vertices()[static_cast<std::size_t>(i)];
        Result<SurfacePoint> at = locateSurfacePoint(mesh, v.position, v.normal);
        ASSERT_TRUE(at.ok()) << at.error();
        double sum = 0;
        for (double w : at->weights)
            sum += w;
        EXPECT_DOUBLE_EQ(sum, 1.0);
        // On a cell boundary the lower cell wins; here both rooms' vertices are distinct.
        if (at->cell == v.cell) {
            EXPECT_NEAR(interpolateAt(*at, values).x, i, 1e-9) << "vertex " << i;
        }
    }
}

TEST(SurfaceQuery, SaysWhyThereIsNoSurface) {
    const Level level = test::closedRoom(0.5);
    const LevelMesh mesh(level, 4);
    const std::vector<Vec3> values(mesh.vertices().size());

    Result<Vec3> air = surfaceValue(mesh, values, {2, 2, 2}, {0, 1, 0});
    ASSERT_FALSE(air.ok());
    EXPECT_EQ(air.error(),
              "no surface facing (0, 1, 0) at (2, 2, 2) (the nearest surface facing that way is "
              "2 m away)");

    Result<Vec3> outside = surfaceValue(mesh, values, {20, 0, 2}, {0, 1, 0});
    ASSERT_FALSE(outside.ok());
    EXPECT_NE(outside.error().find("outside every cell"), std::string::npos) << outside.error();

    // The floor seen from below: wrong way.
    Result<Vec3> below = surfaceValue(mesh, values, {2, 0, 2}, {0, -1, 0});
    ASSERT_FALSE(below.ok());
    EXPECT_NE(below.error().find("no surface facing"), std::string::npos) << below.error();

    // The open side between the rooms has no wall.
    Result<Vec3> open = surfaceValue(mesh, values, {4, 2, 2}, {-1, 0, 0});
    ASSERT_FALSE(open.ok());

    // A little off the floor is still the floor (within the tolerance), a little more is not.
    const double tol = kSurfaceQueryTolerance * mesh.cellSize();
    EXPECT_TRUE(surfaceValue(mesh, values, {2, 0.5 * tol, 2}, {0, 1, 0}).ok());
    EXPECT_FALSE(surfaceValue(mesh, values, {2, 2 * tol, 2}, {0, 1, 0}).ok());
}

TEST(SurfaceQuery, CellMeanIsAreaWeighted) {
    const Level level = test::closedRoom(0.5);
    const LevelMesh mesh(level, 4);
    std::vector<Vec3> values;
    for (const LevelVertex& v : mesh.vertices())
        values.push_back(v.group == SurfaceGroup::Floor ? Vec3(1, 2, 3) : Vec3(0, 0, 0));
    // A dead end: floor 16 m^2 of 5 faces x 16 m^2.
    const Vec3 all = cellMean(mesh, values, 0);
    EXPECT_NEAR(all.x, 0.2, 1e-15);
    EXPECT_NEAR(all.z, 0.6, 1e-15);
    EXPECT_EQ(cellMean(mesh, values, 1, SurfaceGroup::Floor), Vec3(1, 2, 3));
    EXPECT_EQ(cellMean(mesh, values, 1, SurfaceGroup::Wall), Vec3(0, 0, 0));
}

} // namespace
} // namespace mrt
