// Runs the real `mrt` binary, as users and scripts do.
#include "CliRun.h"
#include "mrt/level/Level.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using mrt::test::CliRun;
using mrt::test::runMrt;

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

const std::string kLevels = std::string(MRT_SOURCE_DIR) + "/levels/";

} // namespace

TEST(Cli, HelpAndVersionGoToStdoutWithExitZero) {
    CliRun help = runMrt("--help");
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_NE(help.out.find("solve"), std::string::npos);
    EXPECT_NE(help.out.find("validate"), std::string::npos);
    CliRun version = runMrt("--version");
    EXPECT_EQ(version.exitCode, 0);
    EXPECT_NE(version.out.find("mrt "), std::string::npos);
}

TEST(Cli, ValidateAcceptsSampleLevelsAndRefusesBrokenOnes) {
    for (const char* name : {"default.json", "closed_room.json", "maze8.json", "maze16.json"}) {
        CliRun r = runMrt("validate " + kLevels + name);
        EXPECT_EQ(r.exitCode, 0) << name << ": " << r.err;
    }
    CliRun bad = runMrt(std::string("validate ") + MRT_TEST_DATA_DIR + "/cli_bad_rotation.json");
    EXPECT_EQ(bad.exitCode, 2);
    EXPECT_NE(bad.err.find("cli_bad_rotation.json"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("cells[1].rotation"), std::string::npos) << bad.err;
    CliRun missing = runMrt("validate " + kLevels + "no_such_level.json");
    EXPECT_EQ(missing.exitCode, 2);
    EXPECT_NE(missing.err.find("no_such_level.json"), std::string::npos);
    CliRun badFlag = runMrt("solve " + kLevels + "closed_room.json --method nonsense");
    EXPECT_EQ(badFlag.exitCode, 2);
}

TEST(Cli, SolveClosedRoomReportsTheEnergyBalance) {
    CliRun r = runMrt("solve " + kLevels + "closed_room.json --method reference --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const mrt::Json j = mrt::Json::parse(r.out);
    EXPECT_EQ(j["method"], "reference");
    EXPECT_EQ(j["modules"], 2);
    EXPECT_EQ(j["lights"], 1);
    EXPECT_EQ(j["vertices"], 2 * 5 * 81);
    for (const char* stage : {"mesh", "direct", "transfer", "solve", "total"})
        EXPECT_TRUE(j["timings_ms"].contains(stage)) << stage;
    const double ratio = j["power"]["indirect"].get<double>() / j["power"]["direct"].get<double>();
    const double rho = 0.5; // closed_room.json's albedo everywhere
    EXPECT_NEAR(ratio, rho / (1 - rho), 0.01 * rho / (1 - rho));
}

TEST(Cli, SolveWritesAPlyWithTheDocumentedProperties) {
    const std::string ply = mrt::test::processTempPath("mrt_cli_lit") + ".ply";
    std::filesystem::remove(ply);
    CliRun r = runMrt("solve " + kLevels + "default.json --json --resolution 4 -o " + ply);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const mrt::Json j = mrt::Json::parse(r.out);
    const std::string data = slurp(ply);
    const std::size_t headerEnd = data.find("end_header\n");
    ASSERT_NE(headerEnd, std::string::npos);
    const std::string header = data.substr(0, headerEnd);
    EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
    const std::size_t vertices = j["vertices"].get<std::size_t>();
    EXPECT_NE(header.find("element vertex " + std::to_string(vertices)), std::string::npos);
    const char* props[] = {"x", "y", "z", "nx", "ny", "nz", "area", "albedo_r", "albedo_g",
                           "albedo_b", "direct_r", "direct_g", "direct_b", "indirect_r",
                           "indirect_g", "indirect_b"};
    std::size_t at = 0;
    for (const char* p : props) {
        at = header.find(std::string("property float ") + p + "\n", at);
        ASSERT_NE(at, std::string::npos) << p; // present and in this order
    }
    // The vertex records add up to the reported power.
    const char* body = data.data() + headerEnd + std::strlen("end_header\n");
    double direct = 0, indirect = 0;
    for (std::size_t i = 0; i < vertices; ++i) {
        float v[16];
        std::memcpy(v, body + i * sizeof v, sizeof v);
        direct += v[6] * (v[10] + v[11] + v[12]) / 3;
        indirect += v[6] * (v[13] + v[14] + v[15]) / 3;
    }
    EXPECT_NEAR(direct, j["power"]["direct"].get<double>(), 1e-4 * direct);
    EXPECT_NEAR(indirect, j["power"]["indirect"].get<double>(), 1e-4 * indirect);
    const std::size_t triangles = j["triangles"].get<std::size_t>();
    EXPECT_EQ(data.size(), headerEnd + 11 + vertices * 64 + triangles * 13);
    std::filesystem::remove(ply);
}

TEST(Cli, SolveRefusesALevelTooLargeForMemoryBeforeAllocating) {
    // A 30 x 30 open hall at resolution 12: every cell sees every other one, so the dense
    // transfer matrix would need terabytes. The refusal must come at once, naming the file.
    mrt::Json level = {{"format", "mrt-level"}, {"version", 1}, {"cells", mrt::Json::array()}};
    for (int z = 0; z < 30; ++z)
        for (int x = 0; x < 30; ++x)
            level["cells"].push_back({{"x", x}, {"z", z}, {"module", "cross"}});
    const std::string path = mrt::test::processTempPath("mrt_cli_huge_hall") + ".json";
    std::ofstream(path) << level.dump();
    CliRun r = runMrt("solve " + path + " --resolution 12");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("too large"), std::string::npos) << r.err;
    std::filesystem::remove(path);
}
