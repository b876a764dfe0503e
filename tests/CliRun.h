#pragma once

// Runs the real `mrt` binary, as users and scripts do, and keeps what it printed. ctest runs
// every test case as its own process, two at a time, so whatever a run writes to a file
// (its stderr here) is named after the process: a fixed name let one test read the other's
// stderr (a CI failure, Cli.ValidateAcceptsSampleLevelsAndRefusesBrokenOnes).

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace mrt::test {

struct CliRun {
    int exitCode = -1; ///< -1 when the command did not exit normally
    std::string out;
    std::string err;
};

/// A path in the test temporary folder that no other test process uses.
inline std::string processTempPath(const std::string& name) {
    return ::testing::TempDir() + name + "_" + std::to_string(::getpid());
}

inline CliRun runMrt(const std::string& args) {
    const std::string errPath = processTempPath("mrt_cli_stderr") + ".txt";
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
    std::ifstream f(errPath, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    r.err = ss.str();
    std::remove(errPath.c_str());
    return r;
}

} // namespace mrt::test
