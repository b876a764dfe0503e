// Scripts expect probe irradiance at a point ("expect": "probe_irradiance").
#include "TestCache.h"
#include "mrt/level/ScriptRunner.h"
#include "mrt/runtime/LightProbes.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

const std::string kSource = "probe_script.json";

/// A closed room of two dead ends lit by one light, relit at resolution 4 (fast).
const std::string kRoom = R"({"do": "paint", "cells": [[0, 0], [1, 0]]},
    {"do": "add_light", "light": {"type": "point", "position": [2.7, 2.6, 1.9],
                                  "intensity": [20, 20, 20]}},
    {"do": "relight", "settings": {"resolution": 4}},)";

std::string script(const std::string& steps) {
    return R"({"format": "mrt-script", "version": 1, "steps": [)" + steps + "]}";
}

/// Runs with the tests' cache of default settings at resolution 4 (the runner reads
/// MRT_CACHE_DIR; TestCache.h), its output in a temporary folder.
class ProbeScript : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_dir = (fs::temp_directory_path() / ("mrt-probe-script-" + std::to_string(getpid())))
                    .string();
        fs::remove_all(s_dir);
        s_cache = test::cacheDir("defaults-r4");
        setenv("MRT_CACHE_DIR", s_cache.c_str(), 1);
    }
    static void TearDownTestSuite() { fs::remove_all(s_dir); }

    ScriptOutcome run(const std::string& text) {
        Result<Script> parsed = parseScript(text, kSource);
        EXPECT_TRUE(parsed.ok()) << parsed.error();
        if (!parsed)
            return {ScriptStatus::Invalid, parsed.error(), -1, 0};
        ScriptOptions options;
        options.outputDir = s_dir + "/out";
        ScriptRunner runner(options);
        return runner.run(*parsed);
    }

    static std::string s_dir, s_cache;
};

std::string ProbeScript::s_dir, ProbeScript::s_cache;

} // namespace

TEST_F(ProbeScript, ValueAndReferenceExpectationsPass) {
    // The value the probes give (computed the same way the runner does), then the script
    // must agree with it and with the reference gather within 10%.
    Level level;
    level.cells.push_back({});
    level.cells[0].module = ModuleType::DeadEnd;
    level.cells[0].rotation = 90;
    level.cells.push_back({});
    level.cells[1].x = 1;
    level.cells[1].module = ModuleType::DeadEnd;
    level.cells[1].rotation = 270;
    Light light;
    light.position = {2.7, 2.6, 1.9};
    light.intensity = {20, 20, 20};
    level.lights.push_back(light);
    RelightSettings settings;
    settings.resolution = 4;
    settings.cacheDir = s_cache;
    const auto probes = lightLevelProbes(level, settings);
    ASSERT_TRUE(probes) << probes.error();
    const double value = mean(*(*probes)->irradiance({5.1, 1.4, 2.2}, {-1, 0, 0}));
    EXPECT_GT(value, 0.1);
    char step[256];
    std::snprintf(step, sizeof step,
                  R"({"expect": "probe_irradiance", "at": [5.1, 1.4, 2.2], "normal": [-1, 0, 0],
                      "value": %.9g, "tolerance": 1e-6, "reference_tolerance": 0.1})",
                  value);
    const ScriptOutcome ok = run(script(kRoom + step));
    EXPECT_EQ(ok.status, ScriptStatus::Passed) << ok.message;
}

TEST_F(ProbeScript, FailuresSayWhereAndWhat) {
    const ScriptOutcome off = run(script(kRoom + R"(
        {"expect": "probe_irradiance", "at": [2, 2, 2], "normal": [0, 1, 0], "channel": "g",
         "value": 1000, "tolerance": 0.05})"));
    EXPECT_EQ(off.status, ScriptStatus::Failed);
    EXPECT_EQ(off.failedStep, 3);
    EXPECT_NE(off.message.find("steps[3] (expect probe_irradiance): probe irradiance (g) at "
                               "(2, 2, 2) facing (0, 1, 0): expected 1000 W/m^2 within 5% "
                               "(950 to 1050), got "),
              std::string::npos)
        << off.message;

    const ScriptOutcome outside = run(script(kRoom + R"(
        {"expect": "probe_irradiance", "at": [9, 2, 2], "normal": [0, 1, 0], "value": 1,
         "tolerance": 1})"));
    EXPECT_EQ(outside.status, ScriptStatus::Failed);
    EXPECT_NE(outside.message.find("(9, 2, 2) is outside every cell"), std::string::npos)
        << outside.message;
}

TEST_F(ProbeScript, InvalidExpectationsAreRefused) {
    Result<Script> noNormal = parseScript(
        script(R"({"expect": "probe_irradiance", "at": [1, 2, 3], "value": 1, "tolerance": 1})"),
        kSource);
    ASSERT_FALSE(noNormal);
    EXPECT_EQ(noNormal.error(), "probe_script.json: steps[0].normal: required key is missing");
    Result<Script> noValue = parseScript(
        script(R"({"expect": "probe_irradiance", "at": [1, 2, 3], "normal": [0, 1, 0]})"), kSource);
    ASSERT_FALSE(noValue);
    EXPECT_EQ(noValue.error(), "probe_script.json: steps[0]: a probe_irradiance expectation "
                               "needs a value (with a tolerance) or a reference_tolerance");
    Result<Script> surfaceKey = parseScript(
        script(R"({"expect": "probe_irradiance", "at": [1, 2, 3], "normal": [0, 1, 0],
                   "component": "direct", "value": 1, "tolerance": 1})"),
        kSource);
    ASSERT_FALSE(surfaceKey);
    EXPECT_EQ(surfaceKey.error(),
              "probe_script.json: steps[0].component: unknown key for this step");
}
