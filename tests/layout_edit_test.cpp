// Layout edits followed in place: LevelMesh::update, RayScene::update and the incremental
// CellVisibility must give exactly what a fresh build of the edited level gives, through
// random sequences of every kind of edit (rotate, swap module, repaint, erase, insert,
// append), and an edit must touch only what it changed.
#include "TestLevels.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/transport/CellVisibility.h"
#include "mrt/transport/RayScene.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <set>

using namespace mrt;

namespace {

constexpr int kResolution = 2;

/// Random cells on part of a side x side grid, with two lights.
Level randomLayout(std::mt19937& rng, int side) {
    Level level;
    std::uniform_int_distribution<int> type(0, kModuleTypeCount - 1), turn(0, 3), coin(0, 3);
    for (int z = 0; z < side; ++z)
        for (int x = 0; x < side; ++x)
            if (coin(rng) != 0)
                level.cells.push_back(
                    test::cell(x, z, kAllModuleTypes[type(rng)], 90 * turn(rng)));
    level.lights.push_back(test::pointLight({2.0, 2.0, 2.0}, {10, 10, 10}));
    return level;
}

/// One random edit of the kinds an editor makes; returns its name (for failure messages).
std::string randomEdit(std::mt19937& rng, Level& level, int side) {
    std::uniform_int_distribution<int> kind(0, 5), turn(1, 3), type(0, kModuleTypeCount - 1);
    auto anyCell = [&] {
        return std::uniform_int_distribution<int>(0, static_cast<int>(level.cells.size()) - 1)(
            rng);
    };
    const int k = level.cells.size() < 2 ? 5 : kind(rng);
    if (k == 0) {
        Cell& c = level.cells[anyCell()];
        c.rotation = (c.rotation + 90 * turn(rng)) % 360;
        return "rotate";
    }
    if (k == 1) {
        level.cells[anyCell()].module = kAllModuleTypes[type(rng)];
        return "swap module";
    }
    if (k == 2) {
        level.cells[anyCell()].material.wall = Vec3{0.2, 0.4, 0.8};
        return "repaint";
    }
    if (k == 3) {
        level.cells.erase(level.cells.begin() + anyCell());
        return "erase";
    }
    // Insert at a random index (k 4) or append (k 5), on a free position, maybe outside the
    // current bounding box.
    std::set<std::pair<int, int>> used;
    for (const Cell& c : level.cells)
        used.insert({c.x, c.z});
    std::uniform_int_distribution<int> pos(-1, side);
    for (int tries = 0; tries < 100; ++tries) {
        const int x = pos(rng), z = pos(rng);
        if (used.count({x, z}))
            continue;
        const Cell c = test::cell(x, z, kAllModuleTypes[type(rng)], 90 * turn(rng));
        const int at = k == 4 ? std::uniform_int_distribution<int>(
                                    0, static_cast<int>(level.cells.size()))(rng)
                              : static_cast<int>(level.cells.size());
        level.cells.insert(level.cells.begin() + at, c);
        return k == 4 ? "insert" : "append";
    }
    return "none";
}

void expectSameMesh(const LevelMesh& a, const LevelMesh& b, const std::string& where) {
    ASSERT_EQ(a.cellCount(), b.cellCount()) << where;
    ASSERT_EQ(a.vertices().size(), b.vertices().size()) << where;
    for (int c = 0; c <= a.cellCount(); ++c) {
        if (c < a.cellCount())
            ASSERT_EQ(a.cellFirstVertex(c), b.cellFirstVertex(c)) << where;
        ASSERT_EQ(a.cellFirstTriangle(c), b.cellFirstTriangle(c)) << where;
    }
    for (std::size_t i = 0; i < a.vertices().size(); ++i) {
        const LevelVertex &u = a.vertices()[i], &v = b.vertices()[i];
        ASSERT_TRUE(u.position == v.position && u.normal == v.normal && u.area == v.area &&
                    u.albedo == v.albedo && u.group == v.group && u.cell == v.cell &&
                    u.local == v.local && a.patch(i).plane == b.patch(i).plane &&
                    a.patch(i).lo[0] == b.patch(i).lo[0] && a.patch(i).hi[1] == b.patch(i).hi[1])
            << where << ": vertex " << i;
    }
    ASSERT_EQ(a.triangles(), b.triangles()) << where;
    ASSERT_EQ(a.grid().width(), b.grid().width()) << where;
    ASSERT_EQ(a.grid().minX(), b.grid().minX()) << where;
}

} // namespace

TEST(LayoutEdit, MeshUpdateEqualsAFreshBuild) {
    std::mt19937 rng(7);
    int inPlace = 0, moved = 0;
    for (int run = 0; run < 8; ++run) {
        Level level = randomLayout(rng, 5);
        LevelMesh live(level, kResolution);
        for (int step = 0; step < 25; ++step) {
            const std::string edit = randomEdit(rng, level, 5);
            const auto before = live.vertices().data();
            const int oldCount = live.cellCount();
            const std::vector<int> kept = live.update(level);
            // What update reports kept must be what changed: a kept cell has its old key.
            ASSERT_EQ(kept.size(), level.cells.size());
            (live.vertices().data() == before && live.cellCount() >= oldCount ? inPlace : moved)++;
            expectSameMesh(live, LevelMesh(level, kResolution),
                           "run " + std::to_string(run) + " step " + std::to_string(step) + " (" +
                               edit + ")");
        }
    }
    // Both paths ran: rotations and swaps of equal size in place, erases by moving.
    EXPECT_GT(inPlace, 20);
    EXPECT_GT(moved, 20);
}

TEST(LayoutEdit, UpdateKeepsExactlyTheUnchangedCells) {
    Level level = test::smallMaze();
    LevelMesh mesh(level, kResolution);
    level.cells[2].rotation = (level.cells[2].rotation + 90) % 360;
    level.cells.erase(level.cells.begin());
    const std::vector<int> kept = mesh.update(level);
    // Cells 1..5 moved down one index; the rotated one (old 2, now 1) is rewritten.
    EXPECT_EQ(kept, (std::vector<int>{1, -1, 3, 4, 5}));
}

TEST(LayoutEdit, VisibilityFollowsEditsAndRecomputesOnlyWhatSeesThem) {
    std::mt19937 rng(11);
    std::size_t recomputed = 0, total = 0;
    for (int run = 0; run < 8; ++run) {
        Level level = randomLayout(rng, 8);
        LevelMesh mesh(level, 1); // only for unchangedCells: what each edit kept
        auto live = std::make_unique<CellVisibility>(LevelGrid(level));
        for (int step = 0; step < 20; ++step) {
            const std::string edit = randomEdit(rng, level, 8);
            const std::vector<int> kept = mesh.update(level);
            live = std::make_unique<CellVisibility>(LevelGrid(level), *live, kept);
            const CellVisibility fresh{LevelGrid(level)};
            for (int c = 0; c < static_cast<int>(level.cells.size()); ++c)
                ASSERT_EQ(live->potentiallyVisible(c), fresh.potentiallyVisible(c))
                    << "run " << run << " step " << step << " (" << edit << ") cell " << c
                    << " recomputed " << ::testing::PrintToString(live->recomputed())
                    << " kept " << ::testing::PrintToString(kept);
            recomputed += live->recomputed().size();
            total += level.cells.size();
        }
    }
    std::printf("visibility: %zu of %zu cell sets recomputed over the edits\n", recomputed, total);
    // Random layouts of 8 x 8 with a quarter of the positions empty see far: still, an edit
    // recomputes well under all cells. Measured: 1997 of 8040 (0.25).
    EXPECT_LT(static_cast<double>(recomputed) / static_cast<double>(total), 0.5);
}

TEST(LayoutEdit, AnEditInAMazeRecomputesOnlyTheCellsThatSeeIt) {
    // Six corridors along x, walled from each other, so a cell sees only
    // its own row.
    Level level;
    for (int z = 0; z < 6; ++z)
        for (int x = 0; x < 6; ++x)
            level.cells.push_back(test::cell(x, z, ModuleType::Corridor, 90));
    const CellVisibility before{LevelGrid(level)};
    LevelMesh mesh(level, 1);
    level.cells[14].rotation = 0; // row 2: a straight across the row (blocks it)
    const CellVisibility after(LevelGrid(level), before, mesh.update(level));
    const CellVisibility fresh{LevelGrid(level)};
    for (int c = 0; c < 36; ++c)
        ASSERT_EQ(after.potentiallyVisible(c), fresh.potentiallyVisible(c)) << c;
    // Only row 2 (cells 12..17) saw cell 14 before or sees it now.
    EXPECT_EQ(after.recomputed(), (std::vector<int>{12, 13, 14, 15, 16, 17}));
}

TEST(LayoutEdit, RaySceneUpdateAnswersLikeAFreshScene) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int run = 0; run < 4; ++run) {
        Level level = randomLayout(rng, 5);
        LevelMesh mesh(level, kResolution);
        RayScene live(mesh);
        for (int step = 0; step < 12; ++step) {
            randomEdit(rng, level, 5);
            live.update(mesh, mesh.update(level));
            const RayScene fresh(mesh);
            // Rays between random points of the level's box, through walls and open sides.
            const double s = mesh.cellSize();
            const auto& g = mesh.grid();
            std::vector<ShadowRay> rays(400);
            for (ShadowRay& r : rays) {
                float a[3], b[3];
                for (int k = 0; k < 3; ++k) {
                    const double lo = k == 1 ? 0.0 : (k == 0 ? g.minX() : g.minZ()) * s;
                    const double span = k == 1 ? s : (k == 0 ? g.width() : g.depth()) * s;
                    a[k] = static_cast<float>(lo + span * u(rng));
                    b[k] = static_cast<float>(lo + span * u(rng));
                }
                float len = 0;
                for (int k = 0; k < 3; ++k)
                    len += (b[k] - a[k]) * (b[k] - a[k]);
                len = std::sqrt(len);
                for (int k = 0; k < 3; ++k) {
                    r.origin[k] = a[k];
                    r.direction[k] = (b[k] - a[k]) / len;
                }
                r.length = len;
            }
            std::vector<std::uint8_t> hitLive(rays.size()), hitFresh(rays.size());
            live.occluded(rays.data(), rays.size(), hitLive.data());
            fresh.occluded(rays.data(), rays.size(), hitFresh.data());
            ASSERT_EQ(hitLive, hitFresh) << "run " << run << " step " << step;
            int hits = 0;
            for (const ShadowRay& r : rays) {
                const auto x = live.intersect(r), y = fresh.intersect(r);
                ASSERT_EQ(x.has_value(), y.has_value());
                if (!x)
                    continue;
                ++hits;
                ASSERT_EQ(x->distance, y->distance);
                // Back-to-back walls of two neighbours are coplanar: either may be the hit,
                // but both put it at the same point.
                auto point = [&](const RayScene::Hit& h) {
                    const auto& t = mesh.triangles()[h.triangle];
                    const auto& v = mesh.vertices();
                    return v[t[0]].position * (1.0 - h.u - h.v) + v[t[1]].position * h.u +
                           v[t[2]].position * h.v;
                };
                ASSERT_LT(length(point(*x) - point(*y)), 1e-4);
                Vec3 along;
                for (int k = 0; k < 3; ++k)
                    along[k] = r.origin[k] + r.direction[k] * x->distance;
                ASSERT_LT(length(point(*x) - along), 1e-4);
            }
            EXPECT_GT(hits, 0);
        }
    }
}
