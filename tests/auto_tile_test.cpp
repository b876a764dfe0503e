#include "mrt/level/AutoTile.h"

#include "mrt/level/LevelEditor.h"

#include <gtest/gtest.h>

namespace mrt {
namespace {

SideSet sides(std::initializer_list<Side> list) {
    SideSet s;
    for (Side side : list)
        s.add(side);
    return s;
}

TEST(AutoTile, TheFourNeighbourRule) {
    using S = Side;
    using M = ModuleType;
    struct Case {
        SideSet neighbours;
        TileChoice tile;
    };
    const Case cases[] = {
        {sides({}), {M::DeadEnd, 0}}, // isolated: the most closed module
        {sides({S::North}), {M::DeadEnd, 0}},
        {sides({S::East}), {M::DeadEnd, 90}},
        {sides({S::South}), {M::DeadEnd, 180}},
        {sides({S::West}), {M::DeadEnd, 270}},
        {sides({S::North, S::South}), {M::Corridor, 0}},
        {sides({S::East, S::West}), {M::Corridor, 90}},
        {sides({S::North, S::East}), {M::Corner, 0}},
        {sides({S::East, S::South}), {M::Corner, 90}},
        {sides({S::South, S::West}), {M::Corner, 180}},
        {sides({S::West, S::North}), {M::Corner, 270}},
        {sides({S::North, S::East, S::South}), {M::Tee, 0}},
        {sides({S::East, S::South, S::West}), {M::Tee, 90}},
        {sides({S::South, S::West, S::North}), {M::Tee, 180}},
        {sides({S::West, S::North, S::East}), {M::Tee, 270}},
        {sides({S::North, S::East, S::South, S::West}), {M::Cross, 0}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE("neighbours 0x" + std::to_string(c.neighbours.bits));
        const TileChoice tile = autoTile(c.neighbours);
        EXPECT_EQ(tile.module, c.tile.module);
        EXPECT_EQ(tile.rotation, c.tile.rotation);
        if (c.neighbours.count() > 0) {
            EXPECT_EQ(openSides(tile.module, tile.rotation).bits, c.neighbours.bits);
        }
    }
}

TEST(AutoTile, OccupiedNeighboursLooksAtTheFourSides) {
    Level level;
    for (auto [x, z] : {std::pair{1, 0}, {2, 1}, {1, 2}, {5, 5}}) {
        Cell c;
        c.x = x;
        c.z = z;
        level.cells.push_back(c);
    }
    EXPECT_EQ(occupiedNeighbours(level, 1, 1).bits,
              sides({Side::North, Side::East, Side::South}).bits);
    EXPECT_EQ(occupiedNeighbours(level, 5, 5).bits, 0);
    EXPECT_EQ(occupiedNeighbours(level, 2, 0).bits, sides({Side::West, Side::South}).bits);
}

TEST(AutoTile, PaintingRetilesTheNeighboursToo) {
    LevelEditor editor;
    ASSERT_TRUE(editor.apply(PaintCells{{{0, 0}}}).ok());
    ASSERT_TRUE(editor.apply(PaintCells{{{1, 0}}}).ok());
    const Level& level = editor.level();
    EXPECT_EQ(level.cells[0].module, ModuleType::DeadEnd);
    EXPECT_EQ(level.cells[0].rotation, 90);
    EXPECT_EQ(level.cells[1].rotation, 270);
    ASSERT_TRUE(editor.apply(PaintCells{{{0, 1}, {1, 1}}}).ok());
    for (const Cell& c : editor.level().cells)
        EXPECT_EQ(c.module, ModuleType::Corner) << c.x << ", " << c.z;
    // Erasing one corner of the 2x2 square leaves an L: two dead ends and a corner.
    ASSERT_TRUE(editor.apply(PaintCells{{{1, 1}}, true}).ok());
    const Level& after = editor.level();
    EXPECT_EQ(after.cells[after.findCell(0, 0)].module, ModuleType::Corner);
    EXPECT_EQ(after.cells[after.findCell(1, 0)].module, ModuleType::DeadEnd);
    EXPECT_EQ(after.cells[after.findCell(1, 0)].rotation, 270);
    EXPECT_EQ(after.cells[after.findCell(0, 1)].module, ModuleType::DeadEnd);
    EXPECT_EQ(after.cells[after.findCell(0, 1)].rotation, 0);
}

} // namespace
} // namespace mrt
