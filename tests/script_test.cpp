#include "mrt/level/ScriptRunner.h"

#include <gtest/gtest.h>

#include <filesystem>

#include <unistd.h>

namespace mrt {
namespace {

const std::string kSource = "test_script.json";

std::string script(const std::string& steps, const std::string& head = "") {
    return R"({"format": "mrt-script", "version": 1, )" + head + R"("steps": [)" + steps + "]}";
}

/// Parsing `text` fails with exactly `message`.
void expectInvalid(const std::string& text, const std::string& message) {
    Result<Script> parsed = parseScript(text, kSource);
    ASSERT_FALSE(parsed.ok()) << "accepted: " << text;
    EXPECT_EQ(parsed.error(), message);
}

ScriptOutcome runText(const std::string& text) {
    Result<Script> parsed = parseScript(text, kSource);
    EXPECT_TRUE(parsed.ok()) << parsed.error();
    if (!parsed)
        return {ScriptStatus::Invalid, parsed.error(), -1, 0};
    ScriptOptions options;
    options.outputDir = ::testing::TempDir() + "mrt_script_test_" + std::to_string(::getpid());
    ScriptRunner runner(options);
    return runner.run(*parsed);
}

// ---- Invalid scripts: refused before anything runs, naming the field --------------------------

TEST(ScriptParse, RefusesWithThePathOfTheField) {
    expectInvalid(script(R"({"do": "place", "x": 1, "module": "corner"})"),
                  "test_script.json: steps[0].z: required key is missing");
    expectInvalid(script(R"({"do": "place", "x": 1, "z": 0, "module": "corner", "rotaton": 90})"),
                  "test_script.json: steps[0].rotaton: unknown key for this step");
    expectInvalid(script(R"({"do": "place", "x": "1", "z": 0, "module": "corner"})"),
                  "test_script.json: steps[0].x: expected an integer, got string \"1\"");
    expectInvalid(script(R"({"do": "place", "x": 1, "z": 0, "module": "spiral"})"),
                  "test_script.json: steps[0].module: unknown module \"spiral\"; expected one of "
                  "dead_end, corridor, corner, tee, cross");
    expectInvalid(script(R"({"do": "rotate", "x": 0, "z": 0}, {"do": "fly"})"),
                  std::string("test_script.json: steps[1].do: unknown step \"fly\"; expected ") +
                      "paint, place, erase, rotate, set_module, add_light, move_light, "
                      "edit_light, remove_light, add_object, move_object, edit_object, "
                      "remove_object, set_material, set_setting, rename, undo, redo, "
                      "begin_group, end_group, cancel_group, relight, save or load");
    expectInvalid(script(R"({"do": "paint", "cells": [[0, 0], [1]]})"),
                  "test_script.json: steps[0].cells[1]: expected a cell [x, z] of two integers, "
                  "got [1]");
    expectInvalid(script(R"({"do": "add_light", "light": {"type": "point", "position": [1, 2, 3],
                                                          "intensity": [1, -1, 1]}})"),
                  "test_script.json: steps[0].light.intensity[1]: intensity -1 is negative");
    expectInvalid(script(R"({"do": "relight", "settings": {"depth": 5}})"),
                  "test_script.json: steps[0].settings.depth: expected an integer in [0, 4]");
    expectInvalid(script(R"({"expect": "irradiance", "at": [2, 0, 2], "normal": [0, 1, 0],
                             "value": 0.8})"),
                  "test_script.json: steps[0]: a value needs a tolerance (relative) or "
                  "absolute_tolerance");
    expectInvalid(script(R"({"expect": "irradiance", "at": [2, 0, 2], "normal": [0, 1, 0],
                             "component": "bounced", "reference_tolerance": 0.1})"),
                  "test_script.json: steps[0].component: expected direct, indirect or total, got "
                  "\"bounced\"");
    expectInvalid(script(R"({"expect": "cell", "x": 0, "z": 0, "open": ["up"]})"),
                  "test_script.json: steps[0].open[0]: expected north, east, south or west, got "
                  "\"up\"");
    expectInvalid(script(R"({"do": "undo", "expect": "count"})"),
                  "test_script.json: steps[0]: a step needs exactly one of \"do\" or \"expect\"");
    expectInvalid(script(R"({"expect": "count"})"),
                  "test_script.json: steps[0]: a count expectation needs cells, lights, objects "
                  "or warnings");
    expectInvalid(R"({"format": "mrt-script", "version": 2, "steps": []})",
                  "test_script.json: version: script version 2 is newer than this build "
                  "supports (up to 1)");
    expectInvalid(R"({"format": "mrt-level", "version": 1, "steps": []})",
                  "test_script.json: format: not a script: expected \"mrt-script\", got "
                  "\"mrt-level\"");
    expectInvalid(R"({"format": "mrt-script", "version": 1})",
                  "test_script.json: steps: required key is missing");
}

TEST(ScriptParse, KeysAndNamesWithControlCharactersStayOnOneLine) {
    // Found by script_loader_fuzz: a key holding "\n" made a two-line message.
    expectInvalid(script(R"({"do": "place", "x": 1, "z": 0, "module": "corner", "a\nb": 1})"),
                  "test_script.json: steps[0].a\\nb: unknown key for this step");
    expectInvalid(script(R"({"do": "place", "x": 1, "z": 0, "module": "co\u0001r"})"),
                  "test_script.json: steps[0].module: unknown module \"co\\u0001r\"; expected "
                  "one of dead_end, corridor, corner, tee, cross");
}

TEST(ScriptParse, SyntaxErrorsAreLocated) {
    Result<Script> parsed =
        parseScript(R"({"format": "mrt-script", "steps": [{"do": }]})", kSource);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.error().rfind("test_script.json: steps[0].do: invalid JSON at byte 43", 0), 0u)
        << parsed.error();
}

TEST(ScriptParse, ReadsEveryStepKind) {
    const std::string text = script(R"(
        {"do": "paint", "cells": [[0, 0], [1, 0]], "erase": false},
        {"do": "place", "x": 3, "z": 0, "module": "corner", "rotation": 90},
        {"do": "rotate", "x": 3, "z": 0, "clockwise": false},
        {"do": "erase", "x": 2, "z": 0, "auto_tile": true},
        {"do": "set_module", "x": 3, "z": 0, "module": "tee"},
        {"do": "add_light", "light": {"type": "point", "position": [2, 2, 2], "intensity": [1, 1, 1]}},
        {"do": "move_light", "index": 0, "position": [1, 1, 1]},
        {"do": "set_material", "group": "wall", "x": 3, "z": 0, "albedo": null},
        {"do": "set_setting", "key": "k", "remove": true},
        {"do": "undo", "all": true}, {"do": "redo", "count": 2},
        {"do": "begin_group", "name": "Drag"}, {"do": "end_group"},
        {"do": "relight", "settings": {"k": 16, "depth": 2}},
        {"do": "save", "path": "out.json"}, {"do": "load", "path": "out.json"},
        {"expect": "cell", "x": 0, "z": 0, "module": "dead_end", "rotation": 90},
        {"expect": "empty", "x": 2, "z": 0},
        {"expect": "count", "cells": 3, "lights": 1},
        {"expect": "warning", "contains": "escape", "present": false},
        {"expect": "irradiance", "at": [2, 0, 2], "normal": [0, 1, 0], "component": "indirect",
         "value": 0.8, "tolerance": 0.05},
        {"expect": "irradiance", "cell": [0, 0], "surface": "floor", "channel": "g",
         "reference_tolerance": 0.1},
        {"expect": "level_equals", "path": "out.json"},
        {"expect": "history", "undo": 1, "dirty": false, "comment": "allowed everywhere"})",
                                    R"("level": "a.json", "name": "all of it", )");
    Result<Script> parsed = parseScript(text, "dir/" + kSource);
    ASSERT_TRUE(parsed.ok()) << parsed.error();
    EXPECT_EQ(parsed->steps.size(), 24u);
    EXPECT_EQ(parsed->level, "a.json");
    EXPECT_EQ(parsed->steps[1].label, "place");
    const Command& place = std::get<Command>(parsed->steps[1].action);
    EXPECT_EQ(std::get<PlaceModule>(place).rotation, 90);
    EXPECT_FALSE(std::get<RotateCell>(std::get<Command>(parsed->steps[2].action)).clockwise);
    EXPECT_TRUE(std::get<EraseCell>(std::get<Command>(parsed->steps[3].action)).autoTile);
    EXPECT_TRUE(std::get<UndoStep>(parsed->steps[9].action).all);
    EXPECT_EQ(std::get<RedoStep>(parsed->steps[10].action).count, 2);
    const auto& irradiance = std::get<ExpectIrradiance>(parsed->steps[20].action);
    EXPECT_EQ(irradiance.component, IrradianceComponent::Indirect);
    EXPECT_EQ(irradiance.value, 0.8);
    EXPECT_EQ(irradiance.tolerance, 0.05);
    const auto& cellMean = std::get<ExpectIrradiance>(parsed->steps[21].action);
    EXPECT_EQ(cellMean.channel, 1);
    EXPECT_EQ(cellMean.surface, SurfaceGroup::Floor);
    EXPECT_EQ(cellMean.referenceTolerance, 0.1);
    EXPECT_EQ(parsed->steps[23].label, "expect history");
}

// ---- Runs: failures name the step and say expected vs actual ---------------------------------

TEST(ScriptRun, FailedExpectationsNameStepAndValues) {
    ScriptOutcome cell = runText(script(R"({"do": "paint", "cells": [[0, 0], [1, 0]]},
        {"expect": "cell", "x": 0, "z": 0, "module": "corner", "rotation": 90})"));
    EXPECT_EQ(cell.status, ScriptStatus::Failed);
    EXPECT_EQ(cell.failedStep, 1);
    EXPECT_EQ(cell.stepsRun, 1);
    EXPECT_EQ(cell.message, "test_script.json: steps[1] (expect cell): cell (0, 0): expected "
                            "corner rotation 90, got dead_end rotation 90");

    ScriptOutcome empty = runText(script(R"({"do": "paint", "cells": [[0, 0]]},
        {"expect": "empty", "x": 0, "z": 0})"));
    EXPECT_EQ(empty.message, "test_script.json: steps[1] (expect empty): cell (0, 0): expected "
                             "no cell, got dead_end rotation 0");

    ScriptOutcome count = runText(script(R"({"expect": "count", "lights": 1})"));
    EXPECT_EQ(count.message,
              "test_script.json: steps[0] (expect count): lights: expected 1, got 0");

    ScriptOutcome warning = runText(script(R"({"do": "paint", "cells": [[0, 0]]},
        {"expect": "warning", "contains": "escape", "present": false})"));
    EXPECT_EQ(warning.message,
              "test_script.json: steps[1] (expect warning): expected no warning containing "
              "\"escape\", got: cell (0, 0): the open north side has no neighbour: light "
              "escapes there");
}

TEST(ScriptRun, IrradianceFailuresSayExpectedAndActual) {
    const std::string room = R"({"do": "paint", "cells": [[0, 0], [1, 0]]},
        {"do": "add_light", "light": {"type": "point", "position": [2, 3, 2], "intensity": [9, 9, 9]}},
        {"do": "relight", "settings": {"method": "reference", "resolution": 2}},)";
    // Directly below the light: 9 / 3^2 = 1 W/m^2.
    ScriptOutcome ok = runText(script(room + R"(
        {"expect": "irradiance", "at": [2, 0, 2], "normal": [0, 1, 0], "component": "direct",
         "value": 1, "tolerance": 1e-9})"));
    EXPECT_EQ(ok.status, ScriptStatus::Passed) << ok.message;

    ScriptOutcome off = runText(script(room + R"(
        {"expect": "irradiance", "at": [2, 0, 2], "normal": [0, 1, 0], "component": "direct",
         "value": 0.8, "tolerance": 0.05})"));
    EXPECT_EQ(off.status, ScriptStatus::Failed);
    EXPECT_EQ(off.message, "test_script.json: steps[3] (expect irradiance): direct irradiance "
                           "(mean of RGB) at (2, 0, 2) facing (0, 1, 0): expected 0.8 W/m^2 "
                           "within 5% (0.76 to 0.84), got 1");

    ScriptOutcome air = runText(script(room + R"(
        {"expect": "irradiance", "at": [2, 1, 2], "normal": [0, 1, 0], "value": 1, "tolerance": 1})"));
    EXPECT_EQ(air.status, ScriptStatus::Failed);
    EXPECT_NE(air.message.find("steps[3] (expect irradiance): no surface facing (0, 1, 0) at "
                               "(2, 1, 2)"),
              std::string::npos)
        << air.message;

    ScriptOutcome nothing = runText(script(R"({"expect": "irradiance", "cell": "all",
        "value": 0, "absolute_tolerance": 0})"));
    EXPECT_EQ(nothing.message, "test_script.json: steps[0] (expect irradiance): cannot light the "
                               "level: the level has no cells to light");
}

TEST(ScriptRun, StepsThatCannotRunFailNamingTheStep) {
    ScriptOutcome rotate = runText(script(R"({"do": "rotate", "x": 4, "z": 4})"));
    EXPECT_EQ(rotate.status, ScriptStatus::Failed);
    EXPECT_EQ(rotate.message, "test_script.json: steps[0] (rotate): Rotate clockwise refused: no "
                              "cell at (4, 4)");
    ScriptOutcome undo =
        runText(script(R"({"do": "paint", "cells": [[0, 0]]}, {"do": "undo", "count": 2})"));
    EXPECT_EQ(undo.message, "test_script.json: steps[1] (undo): asked to undo 2 steps, only 1 "
                            "could be undone");
    ScriptOutcome load = runText(script(R"({"do": "load", "path": "no_such_level.json"})"));
    EXPECT_EQ(load.status, ScriptStatus::Failed);
    EXPECT_NE(load.message.find("steps[0] (load): cannot open"), std::string::npos) << load.message;
}

TEST(ScriptRun, AMissingStartLevelMakesTheScriptInvalid) {
    ScriptOutcome outcome = runText(script("", R"("level": "no_such_level.json", )"));
    EXPECT_EQ(outcome.status, ScriptStatus::Invalid);
    EXPECT_NE(outcome.message.find("test_script.json: level: cannot open"), std::string::npos)
        << outcome.message;
}

TEST(ScriptRun, LevelEqualsNamesTheFirstDifference) {
    ScriptOutcome outcome = runText(script(R"({"do": "paint", "cells": [[0, 0], [1, 0]]},
        {"do": "save", "path": "eq.json"}, {"do": "rotate", "x": 1, "z": 0},
        {"expect": "level_equals", "path": "eq.json"})"));
    EXPECT_EQ(outcome.status, ScriptStatus::Failed);
    EXPECT_NE(outcome.message.find("first difference (this level vs the file): "
                                   "cells[1].rotation: 0 vs 270"),
              std::string::npos)
        << outcome.message;
}

} // namespace
} // namespace mrt
