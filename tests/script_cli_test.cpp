// Runs the real `mrt script`, as CI does.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

struct CliRun {
    int exitCode = -1;
    std::string out;
    std::string err;
};

CliRun runMrt(const std::string& args) {
    const std::string errPath =
        ::testing::TempDir() + "mrt_script_cli_stderr_" + std::to_string(::getpid()) + ".txt";
    const std::string cmd = std::string(MRT_BIN_DIR) + "/mrt " + args + " 2>" + errPath;
    CliRun r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe)
        return r;
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0)
        r.out.append(buf.data(), n);
    const int status = pclose(pipe);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream f(errPath);
    std::stringstream ss;
    ss << f.rdbuf();
    r.err = ss.str();
    return r;
}

const std::string kData = std::string(MRT_TEST_DATA_DIR) + "/";
const std::string kScripts = std::string(MRT_SOURCE_DIR) + "/tests/scripts/";
const std::string kOut = " --output-dir " + ::testing::TempDir() + "mrt_script_cli_out";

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
