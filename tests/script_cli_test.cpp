// Runs the real `mrt script`, as CI does.
#include "CliRun.h"

#include <gtest/gtest.h>

#include <string>

namespace {

using mrt::test::CliRun;
using mrt::test::runMrt;

const std::string kData = std::string(MRT_TEST_DATA_DIR) + "/";
const std::string kScripts = std::string(MRT_SOURCE_DIR) + "/tests/scripts/";
const std::string kOut = " --output-dir " + mrt::test::processTempPath("mrt_script_cli_out");

TEST(ScriptCli, AFailingScriptExitsOneNamingScriptStepAndValues) {
    CliRun r = runMrt("script " + kData + "script_fails_at_step.json" + kOut);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.out.find("FAIL "), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("script_fails_at_step.json: steps[2] (expect cell): cell (0, 0): "
                         "expected corner rotation 90, got dead_end rotation 90"),
              std::string::npos)
        << r.err;
}

TEST(ScriptCli, AnInvalidScriptExitsTwoNamingTheField) {
    CliRun r = runMrt("script " + kData + "script_invalid.json" + kOut);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("script_invalid.json: steps[1].rotaton: unknown key for this step"),
              std::string::npos)
        << r.err;
    CliRun missing = runMrt("script " + kData + "no_such_script.json" + kOut);
    EXPECT_EQ(missing.exitCode, 2);
    EXPECT_NE(missing.err.find("no_such_script.json"), std::string::npos) << missing.err;
}

TEST(ScriptCli, SeveralScriptsReportEachAndTheWorstExitCode) {
    CliRun r = runMrt("script " + kScripts + "paint_maze.json " + kScripts +
                      "rotate_four_times.json " + kData + "script_fails_at_step.json" + kOut);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.out.find("PASS " + kScripts + "paint_maze.json"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("PASS " + kScripts + "rotate_four_times.json"), std::string::npos);
    EXPECT_NE(r.out.find("2 of 3 scripts passed"), std::string::npos) << r.out;
    CliRun pass = runMrt("script " + kScripts + "paint_maze.json" + kOut);
    EXPECT_EQ(pass.exitCode, 0) << pass.err;
}

} // namespace
