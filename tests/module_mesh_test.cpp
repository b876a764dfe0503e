#include "TestLevels.h"

#include "mrt/geometry/ModuleMesh.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mrt;

TEST(Side, RotationIsClockwiseSeenFromAbove) {
    EXPECT_EQ(rotateSide(Side::North, 90), Side::East);
    EXPECT_EQ(rotateSide(Side::East, 90), Side::South);
    EXPECT_EQ(rotateSide(Side::West, 90), Side::North);
    EXPECT_EQ(rotateSide(Side::North, 270), Side::West);
    EXPECT_EQ(oppositeSide(Side::East), Side::West);
}

TEST(ModuleType, OpenSidesMatchTheDefinitions) {
    EXPECT_EQ(openSidesAtRotation0(ModuleType::DeadEnd).count(), 1);
    EXPECT_TRUE(openSidesAtRotation0(ModuleType::DeadEnd).has(Side::North));
    EXPECT_TRUE(openSides(ModuleType::Corner, 0).has(Side::North));
    EXPECT_TRUE(openSides(ModuleType::Corner, 0).has(Side::East));
    // Corner at 90: north->east, east->south.
    SideSet c90 = openSides(ModuleType::Corner, 90);
    EXPECT_TRUE(c90.has(Side::East) && c90.has(Side::South));
    EXPECT_EQ(c90.count(), 2);
    SideSet t270 = openSides(ModuleType::Tee, 270);
    EXPECT_TRUE(t270.has(Side::West) && t270.has(Side::North) && t270.has(Side::East));
    EXPECT_FALSE(t270.has(Side::South));
    EXPECT_EQ(openSides(ModuleType::Cross, 180).count(), 4);
    EXPECT_EQ(moduleTypeFromName("tee"), ModuleType::Tee);
    EXPECT_FALSE(moduleTypeFromName("t-junction").has_value());
}

class ModuleMeshAllTypes : public ::testing::TestWithParam<ModuleType> {};

TEST_P(ModuleMeshAllTypes, FacesVerticesAndAreas) {
    const ModuleType type = GetParam();
    const int res = 5;
    const double s = 4.0;
    ModuleMesh mesh(type, res, s);
    const int walls = 4 - openSidesAtRotation0(type).count();
    ASSERT_EQ(static_cast<int>(mesh.faces().size()), 2 + walls);
    ASSERT_EQ(mesh.vertices().size(), mesh.faces().size() * (res + 1) * (res + 1));
    ASSERT_EQ(mesh.triangles().size(), mesh.faces().size() * 2 * res * res);

    std::vector<double> faceArea(mesh.faces().size(), 0.0);
    for (const ModuleVertex& v : mesh.vertices()) {
        faceArea[v.face] += v.area;
        EXPECT_NEAR(v.area, v.patch.area(), 1e-12);
        // Inward normal: a step along it from the patch centre goes into the open cube.
        const Vec3 inside = v.patch.center() + v.normal * 0.01;
        for (int k = 0; k < 3; ++k) {
            EXPECT_GT(inside[k], 0.0);
            EXPECT_LT(inside[k], s);
        }
    }
    for (double a : faceArea)
        EXPECT_NEAR(a, s * s, 1e-9);

    // Walls stand exactly on the closed sides.
    for (const ModuleFace& f : mesh.faces()) {
        if (f.group != SurfaceGroup::Wall)
            continue;
        ASSERT_TRUE(f.side.has_value());
        EXPECT_FALSE(openSidesAtRotation0(type).has(*f.side));
    }

    // Triangles wind counter-clockwise seen from inside.
    for (const auto& t : mesh.triangles()) {
        const auto& a = mesh.vertices()[t[0]];
        const Vec3 n = cross(mesh.vertices()[t[1]].position - a.position,
                             mesh.vertices()[t[2]].position - a.position);
        EXPECT_GT(dot(n, a.normal), 0.0);
    }
}

INSTANTIATE_TEST_SUITE_P(AllTypes, ModuleMeshAllTypes, ::testing::ValuesIn(kAllModuleTypes));

TEST(ModulePlacement, RotationMovesWallsToRotatedSides) {
    // A dead end (open north) at rotation 90 opens east: its walls are north, south, west.
    ModuleMesh mesh(ModuleType::DeadEnd, 2, 4.0);
    ModulePlacement placement{3, -2, 90, 4.0};
    for (const ModuleFace& f : mesh.faces()) {
        if (!f.side)
            continue;
        const Side world = rotateSide(*f.side, 90);
        const AxisRect r = placement.worldFromModuleRect(f.rect);
        EXPECT_NEAR(r.area(), 16.0, 1e-12);
        switch (world) {
        case Side::North: EXPECT_EQ(r.axis, 2); EXPECT_EQ(r.sign, 1); EXPECT_EQ(r.plane, -8.0); break;
        case Side::South: EXPECT_EQ(r.axis, 2); EXPECT_EQ(r.sign, -1); EXPECT_EQ(r.plane, -4.0); break;
        case Side::West: EXPECT_EQ(r.axis, 0); EXPECT_EQ(r.sign, 1); EXPECT_EQ(r.plane, 12.0); break;
        case Side::East: ADD_FAILURE() << "the open side got a wall"; break;
        }
    }
}

TEST(LevelMesh, AssemblyKeepsCellAndLocalIndices) {
    Level level = test::smallMaze();
    level.cells[4].material.wall = Vec3{0.1, 0.2, 0.3};
    LevelMesh mesh(level, 4);
    ASSERT_EQ(mesh.cellCount(), 6);
    std::size_t expected = 0;
    for (int c = 0; c < mesh.cellCount(); ++c) {
        const ModuleMesh& mm = mesh.moduleMesh(level.cells[c].module);
        ASSERT_EQ(mesh.cellVertexCount(c), static_cast<int>(mm.vertices().size()));
        expected += mm.vertices().size();
        for (int i = 0; i < mesh.cellVertexCount(c); ++i) {
            const LevelVertex& v = mesh.vertices()[mesh.cellFirstVertex(c) + i];
            EXPECT_EQ(v.cell, c);
            EXPECT_EQ(v.local, i);
            EXPECT_GE(v.position.x, level.cells[c].x * 4.0);
            EXPECT_LE(v.position.x, (level.cells[c].x + 1) * 4.0);
            EXPECT_GE(v.position.z, level.cells[c].z * 4.0);
            EXPECT_LE(v.position.z, (level.cells[c].z + 1) * 4.0);
            EXPECT_NEAR(length(v.normal), 1.0, 1e-12);
            const Vec3 expectAlbedo = level.albedo(c, v.group);
            EXPECT_EQ(v.albedo, expectAlbedo);
        }
    }
    EXPECT_EQ(mesh.vertices().size(), expected);
    EXPECT_EQ(mesh.vertices()[mesh.cellFirstVertex(4) + mesh.cellVertexCount(4) - 1].albedo,
              (Vec3{0.1, 0.2, 0.3})); // last face of a corner is a wall
}

TEST(LevelGrid, PassableNeedsBothSidesOpen) {
    Level level;
    // (0,0) cross, (1,0) dead end open north: its west side is a wall.
    level.cells = {test::cell(0, 0, ModuleType::Cross, 0),
                   test::cell(1, 0, ModuleType::DeadEnd, 0)};
    LevelGrid grid(level);
    EXPECT_FALSE(grid.passable(0, Side::East)); // blocked by the dead end's wall
    EXPECT_TRUE(grid.escapes(0, Side::West));   // open, nothing beyond
    EXPECT_TRUE(grid.escapes(1, Side::North));
    EXPECT_FALSE(grid.escapes(0, Side::East));
    EXPECT_EQ(grid.neighbour(0, Side::East), 1);
    EXPECT_EQ(grid.neighbour(0, Side::North), -1);
}
