#include "mrt/level/LevelEditor.h"

#include "mrt/level/LevelIO.h"
#include "mrt/util/Check.h"

#include "TestLevels.h"

#include <gtest/gtest.h>

namespace mrt {
namespace {

Level defaultLevel() {
    Result<Level> level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/default.json");
    MRT_CHECK(level.ok(), "%s", level.error().c_str());
    return *level;
}

Light spot(Vec3 position) {
    Light l;
    l.type = LightType::Spot;
    l.position = position;
    l.direction = {0, -2, 0};
    l.intensity = {5, 6, 7};
    l.innerAngle = 10;
    l.outerAngle = 30;
    return l;
}

// ---- Level equality ---------------------------------------------------------------------------

TEST(LevelEquality, ComparesEverythingIncludingUnknownKeys) {
    const Level a = defaultLevel();
    Level b = a;
    EXPECT_TRUE(a == b);
    EXPECT_EQ(levelDifference(a, b), "");

    b.cells[3].extra["tag"] = "door";
    EXPECT_FALSE(a == b);
    EXPECT_EQ(levelDifference(a, b), "cells[3].tag: (missing) vs \"door\"");

    b = a;
    b.cells[2].rotation = 270;
    EXPECT_FALSE(a == b);
    EXPECT_EQ(levelDifference(a, b), "cells[2].rotation: 90 vs 270");

    b = a;
    b.materials.extra["trim"] = Json::array({0.1, 0.2, 0.3});
    EXPECT_FALSE(a == b);
    b = a;
    b.settings["exposure"] = 1.5;
    EXPECT_FALSE(a == b);
    b = a;
    std::swap(b.cells[0], b.cells[1]); // order is part of the level
    EXPECT_FALSE(a == b);
    b = a;
    b.lights.pop_back();
    EXPECT_EQ(levelDifference(a, b), "lights: 3 elements vs 2");
}

TEST(LevelEquality, PointLightsIgnoreSpotFieldsAsTheFileDoes) {
    Light a = test::pointLight({1, 2, 3}, {1, 1, 1});
    Light b = a;
    b.direction = {1, 0, 0};
    EXPECT_TRUE(a == b) << "a file holds no direction for a point light";
    a.type = b.type = LightType::Spot;
    EXPECT_FALSE(a == b);
}

// ---- Commands, undo and redo ------------------------------------------------------------------

TEST(LevelEditor, PlaceUndoRedo) {
    LevelEditor editor;
    EXPECT_FALSE(editor.canUndo());
    EXPECT_FALSE(editor.canRedo());
    ASSERT_TRUE(editor.apply(PlaceModule{3, 0, ModuleType::Corner, 90}).ok());
    ASSERT_EQ(editor.level().cells.size(), 1u);
    EXPECT_EQ(editor.level().cells[0].module, ModuleType::Corner);
    EXPECT_EQ(editor.level().cells[0].rotation, 90);
    EXPECT_EQ(editor.undoName(), "Place corner");
    EXPECT_TRUE(editor.undo());
    EXPECT_TRUE(editor.level().cells.empty());
    EXPECT_EQ(editor.redoName(), "Place corner");
    EXPECT_FALSE(editor.undo());
    EXPECT_TRUE(editor.redo());
    EXPECT_EQ(editor.level().cells.size(), 1u);
    EXPECT_FALSE(editor.redo());
}

TEST(LevelEditor, PlacingOnACellKeepsItsMaterialAndKeys) {
    Level start = defaultLevel();
    start.cells[5].extra["tag"] = "shrine";
    LevelEditor editor(start);
    const Cell before = editor.level().cells[5]; // (1, 1), blue wall override
    ASSERT_TRUE(editor.apply(PlaceModule{before.x, before.z, ModuleType::Cross, 0}).ok());
    const Cell& after = editor.level().cells[5];
    EXPECT_EQ(after.module, ModuleType::Cross);
    EXPECT_TRUE(after.material == before.material);
    EXPECT_EQ(after.extra, before.extra);
    EXPECT_EQ(editor.level().cells.size(), start.cells.size());
}

TEST(LevelEditor, EveryCommandUndoesAndRedoesExactly) {
    const Level start = defaultLevel();
    const std::vector<Command> commands = {
        PlaceModule{7, 7, ModuleType::Tee, 180},
        PlaceModule{1, 1, ModuleType::Corridor, 90},
        EraseCell{2, 1},
        EraseCell{2, 1, true},
        RotateCell{0, 0, true},
        RotateCell{0, 0, false},
        SetModuleType{3, 2, ModuleType::Cross},
        PaintCells{{{4, 0}, {4, 1}, {5, 1}}},
        PaintCells{{{1, 0}, {2, 0}}, true},
        AddLight{spot({6, 3, 6})},
        MoveLight{1, {13, 2, 2.5}},
        EditLight{0, spot({2, 3, 2})},
        RemoveLight{0},
        AddObject{Object{ObjectType::Sphere, {2, 1, 2}, 0.25, Json::object()}},
        MoveObject{0, {5, 1, 5}},
        EditObject{0, Object{ObjectType::Sphere, {6, 1, 10}, 0.75, Json::object()}},
        RemoveObject{0},
        SetLevelMaterial{SurfaceGroup::Floor, {0.3, 0.4, 0.5}},
        SetCellMaterial{0, 0, SurfaceGroup::Ceiling, Vec3{0.9, 0.9, 0.1}},
        SetCellMaterial{1, 1, SurfaceGroup::Wall, std::nullopt},
        SetSetting{"resolution", Json(4)},
        SetSetting{"missing", std::nullopt},
        RenameLevel{"Renamed"},
    };
    for (const Command& command : commands) {
        SCOPED_TRACE(commandName(command));
        LevelEditor editor(start);
        Status s = editor.apply(command);
        ASSERT_TRUE(s.ok()) << s.error();
        const Level after = editor.level();
        if (std::holds_alternative<SetSetting>(command) && !std::get<SetSetting>(command).value) {
            // Removing a key that is not there changes nothing and records nothing.
            EXPECT_FALSE(editor.canUndo());
            continue;
        }
        EXPECT_FALSE(after == start);
        ASSERT_TRUE(editor.canUndo());
        EXPECT_EQ(editor.undoName(), commandName(command));
        ASSERT_TRUE(editor.undo());
        EXPECT_EQ(levelDifference(editor.level(), start), "");
        ASSERT_TRUE(editor.redo());
        EXPECT_EQ(levelDifference(editor.level(), after), "");
    }
}

TEST(LevelEditor, RefusedCommandsChangeNothing) {
    LevelEditor editor(defaultLevel());
    const Level start = editor.level();
    const std::uint64_t count = editor.editCount();
    struct Case {
        Command command;
        const char* message;
    };
    Light negative = test::pointLight({1, 1, 1}, {1, -1, 1});
    Light badSpot = spot({1, 1, 1});
    badSpot.outerAngle = 95;
    const std::vector<Case> cases = {
        {RotateCell{9, 9, true}, "no cell at (9, 9)"},
        {EraseCell{-1, 0}, "no cell at (-1, 0)"},
        {PlaceModule{0, 0, ModuleType::Tee, 45}, "rotation 45 is not one of 0, 90, 180, 270"},
        {PlaceModule{200000, 0, ModuleType::Tee, 0}, "out of range"},
        {AddLight{negative}, "must be finite and not negative"},
        {AddLight{badSpot}, "outer_angle 95 must be above 0 and below 90"},
        {MoveLight{3, {0, 0, 0}}, "no light 3 (the level has 3)"},
        {RemoveObject{1}, "no object 1 (the level has 1)"},
        {SetLevelMaterial{SurfaceGroup::Wall, {0.5, 1.0, 0.5}}, "[0, 1)"},
        {SetCellMaterial{5, 5, SurfaceGroup::Wall, Vec3{0.1, 0.1, 0.1}}, "no cell at (5, 5)"},
        {SetSetting{"", Json(1)}, "needs a key"},
        {PaintCells{{{0, 0}, {0, 100001}}}, "out of range"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(commandName(c.command));
        Status s = editor.apply(c.command);
        ASSERT_FALSE(s.ok());
        EXPECT_NE(s.error().find(c.message), std::string::npos) << s.error();
    }
    EXPECT_TRUE(editor.level() == start);
    EXPECT_FALSE(editor.canUndo());
    EXPECT_EQ(editor.editCount(), count);
    EXPECT_FALSE(editor.dirty());
}

TEST(LevelEditor, SpotDirectionIsNormalizedAsLoadingDoes) {
    LevelEditor editor;
    ASSERT_TRUE(editor.apply(AddLight{spot({1, 1, 1})}).ok());
    EXPECT_EQ(editor.level().lights[0].direction, Vec3(0, -1, 0));
}

TEST(LevelEditor, CommandNamesForTheMenu) {
    EXPECT_EQ(commandName(PlaceModule{0, 0, ModuleType::DeadEnd, 0}), "Place dead_end");
    EXPECT_EQ(commandName(RotateCell{0, 0, false}), "Rotate counter-clockwise");
    EXPECT_EQ(commandName(PaintCells{}), "Paint");
    EXPECT_EQ(commandName(PaintCells{{}, true}), "Erase paint");
    EXPECT_EQ(commandName(AddLight{spot({})}), "Add spot light");
    EXPECT_EQ(commandName(SetCellMaterial{0, 0, SurfaceGroup::Floor, std::nullopt}),
              "Clear cell floor material");
    EXPECT_EQ(commandName(SetSetting{"exposure", Json(1)}), "Change setting exposure");
}

TEST(LevelEditor, ACommandThatChangesNothingRecordsNothing) {
    LevelEditor editor(defaultLevel());
    const Cell& c = editor.level().cells[0];
    ASSERT_TRUE(editor.apply(PlaceModule{c.x, c.z, c.module, c.rotation}).ok());
    ASSERT_TRUE(editor.apply(MoveLight{0, editor.level().lights[0].position}).ok());
    EXPECT_FALSE(editor.canUndo());
    EXPECT_FALSE(editor.dirty());
    EXPECT_EQ(editor.editCount(), 0u);
}

// ---- Groups: one drag, one undo step ----------------------------------------------------------

TEST(LevelEditor, ADragIsOneUndoStep) {
    LevelEditor editor(defaultLevel());
    const Level start = editor.level();
    ASSERT_TRUE(editor.apply(RotateCell{0, 0, true}).ok());
    const Level rotated = editor.level();

    editor.beginGroup(); // mouse-down
    for (int i = 1; i <= 60; ++i)
        ASSERT_TRUE(editor.apply(MoveLight{1, {13 - 0.1 * i, 2.5, 2.2}}).ok());
    EXPECT_TRUE(editor.inGroup());
    EXPECT_EQ(editor.undoName(), "Move light");
    editor.endGroup(); // mouse-up
    EXPECT_EQ(editor.undoCount(), 2u);
    EXPECT_EQ(editor.level().lights[1].position, Vec3(7, 2.5, 2.2));

    ASSERT_TRUE(editor.undo());
    EXPECT_EQ(levelDifference(editor.level(), rotated), "");
    ASSERT_TRUE(editor.redo());
    EXPECT_EQ(editor.level().lights[1].position, Vec3(7, 2.5, 2.2));
    ASSERT_TRUE(editor.undo());
    ASSERT_TRUE(editor.undo());
    EXPECT_EQ(levelDifference(editor.level(), start), "");
}

TEST(LevelEditor, AStrokeIsOneStepNamedByTheGroup) {
    LevelEditor editor;
    editor.beginGroup("Paint stroke");
    editor.beginGroup(); // nested: only the outer group counts
    for (int x = 0; x < 5; ++x)
        ASSERT_TRUE(editor.apply(PaintCells{{{x, 0}}}).ok());
    editor.endGroup();
    EXPECT_TRUE(editor.inGroup());
    editor.endGroup();
    EXPECT_FALSE(editor.inGroup());
    EXPECT_EQ(editor.undoCount(), 1u);
    EXPECT_EQ(editor.undoName(), "Paint stroke");
    EXPECT_EQ(editor.level().cells.size(), 5u);
    ASSERT_TRUE(editor.undo());
    EXPECT_TRUE(editor.level().cells.empty());
}

TEST(LevelEdit, ConsecutiveReplacesOfOneElementFoldIntoOne) {
    Level level = defaultLevel();
    const Level start = level;
    LevelEdit edit;
    for (int i = 0; i < 100; ++i) {
        Light light = level.lights[2];
        light.position.x += 0.01;
        edit.replaceLight(level, 2, light);
    }
    EXPECT_EQ(edit.size(), 1u) << "a drag keeps one change, however long";
    Cell cell = level.cells[0];
    cell.rotation = 180;
    edit.replaceCell(level, 0, cell);
    edit.eraseCell(level, 0);
    EXPECT_EQ(edit.size(), 3u);
    const Level after = level;
    edit.undo(level);
    EXPECT_EQ(levelDifference(level, start), "");
    edit.redo(level);
    EXPECT_EQ(levelDifference(level, after), "");
    const ChangeSummary summary = edit.summary();
    EXPECT_TRUE(summary.lights);
    EXPECT_TRUE(summary.layout);
    EXPECT_FALSE(summary.materials);
    EXPECT_EQ(summary.cells, (std::vector<CellCoord>{{0, 0}}));
}

TEST(LevelEditor, CancelGroupRestoresTheLevelAndRecordsNothing) {
    LevelEditor editor(defaultLevel());
    const Level start = editor.level();
    editor.beginGroup();
    ASSERT_TRUE(editor.apply(MoveLight{0, {3, 3, 3}}).ok());
    ASSERT_TRUE(editor.apply(PaintCells{{{9, 9}}}).ok());
    editor.cancelGroup();
    EXPECT_EQ(levelDifference(editor.level(), start), "");
    EXPECT_FALSE(editor.canUndo());
    EXPECT_FALSE(editor.dirty());
}

TEST(LevelEditor, ADragBackToTheStartLeavesNoStep) {
    LevelEditor editor(defaultLevel());
    const Vec3 p = editor.level().lights[0].position;
    editor.beginGroup();
    ASSERT_TRUE(editor.apply(MoveLight{0, {3, 3, 3}}).ok());
    ASSERT_TRUE(editor.apply(MoveLight{0, p}).ok());
    editor.endGroup();
    EXPECT_FALSE(editor.canUndo());
}

// ---- Dirty flag and edit counter --------------------------------------------------------------

TEST(LevelEditor, DirtyFollowsTheSavedState) {
    LevelEditor editor(defaultLevel());
    EXPECT_FALSE(editor.dirty());
    ASSERT_TRUE(editor.apply(RotateCell{0, 0, true}).ok());
    EXPECT_TRUE(editor.dirty());
    editor.undo();
    EXPECT_FALSE(editor.dirty()) << "back at the loaded state";
    editor.redo();
    editor.markClean(); // saved here
    EXPECT_FALSE(editor.dirty());
    editor.undo();
    EXPECT_TRUE(editor.dirty());
    editor.redo();
    EXPECT_FALSE(editor.dirty());
    editor.undo();
    ASSERT_TRUE(editor.apply(RotateCell{1, 0, true}).ok()); // the saved state is gone
    EXPECT_TRUE(editor.dirty());
    editor.undo();
    EXPECT_TRUE(editor.dirty());
    editor.setLevel(defaultLevel());
    EXPECT_FALSE(editor.dirty());
    EXPECT_FALSE(editor.canUndo());
}

TEST(LevelEditor, ChangesSinceTellsTheRuntimeWhatToUpdate) {
    LevelEditor editor(defaultLevel());
    const std::uint64_t c0 = editor.editCount();
    ASSERT_TRUE(editor.apply(MoveLight{0, {2, 2, 2}}).ok());
    const std::uint64_t c1 = editor.editCount();
    EXPECT_EQ(c1, c0 + 1);
    std::optional<ChangeSummary> lightsOnly = editor.changesSince(c0);
    ASSERT_TRUE(lightsOnly.has_value());
    EXPECT_TRUE(lightsOnly->lights);
    EXPECT_FALSE(lightsOnly->layout);
    EXPECT_TRUE(lightsOnly->cells.empty());

    ASSERT_TRUE(editor.apply(RotateCell{3, 2, true}).ok());
    ASSERT_TRUE(editor.apply(SetCellMaterial{0, 0, SurfaceGroup::Wall, Vec3{0.2, 0.2, 0.2}}).ok());
    std::optional<ChangeSummary> since1 = editor.changesSince(c1);
    ASSERT_TRUE(since1.has_value());
    EXPECT_FALSE(since1->lights);
    EXPECT_TRUE(since1->layout);
    EXPECT_TRUE(since1->cellMaterials);
    EXPECT_EQ(since1->cells, (std::vector<CellCoord>{{3, 2}, {0, 0}}));

    // Undo is a change too.
    const std::uint64_t c3 = editor.editCount();
    editor.undo();
    EXPECT_EQ(editor.editCount(), c3 + 1);
    EXPECT_TRUE(editor.changesSince(c3)->cellMaterials);
    EXPECT_TRUE(editor.changesSince(editor.editCount())->empty());
    EXPECT_FALSE(editor.changesSince(editor.editCount() + 1).has_value());

    // A new level: everything must be updated.
    editor.setLevel(Level{});
    EXPECT_FALSE(editor.changesSince(c3).has_value());
    EXPECT_TRUE(editor.changesSince(editor.editCount())->empty());
}

TEST(LevelEditor, ChangesSinceForgetsBeyondItsLog) {
    LevelEditor editor(defaultLevel());
    for (std::size_t i = 0; i < LevelEditor::kChangeLogSize + 5; ++i)
        ASSERT_TRUE(editor.apply(RotateCell{0, 0, true}).ok());
    EXPECT_FALSE(editor.changesSince(0).has_value());
    EXPECT_TRUE(editor.changesSince(10).has_value());
}

} // namespace
} // namespace mrt
