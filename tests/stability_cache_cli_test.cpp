// Data safety at the command line: a corrupt, truncated or foreign cache file costs one line
// on stderr and a recompute, never a crash or a wrong result; a sound cache prints nothing.
#include "mrt/level/LevelIO.h"
#include "mrt/util/AtomicFile.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct CliRun {
    int exitCode = -1;
    std::string out, err;
};

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

void overwrite(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    for (std::string line; std::getline(ss, line);)
        out.push_back(line);
    return out;
}

class StabilityCacheCli : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = fs::temp_directory_path() / ("mrt-cache-cli-" + std::to_string(getpid()));
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
        // A closed room of two dead ends at resolution 2, small precompute settings.
        mrt::Level level;
        level.settings["resolution"] = 2;
        mrt::Cell a, b;
        a.module = b.module = mrt::ModuleType::DeadEnd;
        a.rotation = 90;
        b.x = 1;
        b.rotation = 270;
        level.cells = {a, b};
        mrt::Light light;
        light.position = {2.7, 2.6, 1.9};
        level.lights.push_back(light);
        m_level = (m_dir / "room.json").string();
        ASSERT_TRUE(mrt::saveLevel(level, m_level).ok());
    }
    void TearDown() override { fs::remove_all(m_dir); }

    CliRun solve() {
        const std::string out = (m_dir / "out.txt").string(), err = (m_dir / "err.txt").string();
        const std::string cmd = std::string(MRT_BIN_DIR) + "/mrt solve " + m_level +
                                " --method mrt --json --samples 200 --kmax 16 --cache-dir " +
                                cacheDir() + " >" + out + " 2>" + err;
        const int status = std::system(cmd.c_str());
        CliRun r;
        r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.out = slurp(out);
        r.err = slurp(err);
        return r;
    }
    std::string cacheDir() const { return (m_dir / "cache").string(); }
    std::string moduleFile() const {
        for (const fs::directory_entry& e : fs::directory_iterator(cacheDir()))
            if (e.path().filename().string().starts_with("dead_end-r2-"))
                return e.path().string();
        return {};
    }
    std::string interfaceFile() const { return cacheDir() + "/interfaces-r2.mrtc"; }

    fs::path m_dir;
    std::string m_level;
};

} // namespace

TEST_F(StabilityCacheCli, EachBadCacheFileCostsExactlyOneLineAndARecompute) {
    const CliRun first = solve();
    ASSERT_EQ(first.exitCode, 0) << first.err;
    EXPECT_EQ(first.err, "") << "computing a missing cache is silent";
    const mrt::Json expected = mrt::Json::parse(first.out)["power"];
    const std::string module = moduleFile();
    ASSERT_FALSE(module.empty());

    struct Damage {
        const char* what;
        std::string file;
        std::function<std::string(std::string)> damage;
        const char* says;
    };
    const Damage cases[] = {
        {"flipped byte", module,
         [](std::string b) {
             b[b.size() / 2] ^= 0x20;
             return b;
         },
         "checksum"},
        {"truncated", module, [](std::string b) { return b.substr(0, b.size() / 3); },
         "truncated"},
        {"empty", module, [](std::string) { return std::string(); }, "truncated"},
        {"garbage", module, [](std::string b) { return std::string(b.size(), 'x'); },
         "not an mrt cache file"},
        {"truncated interfaces", interfaceFile(),
         [](std::string b) { return b.substr(0, b.size() - 7); }, "truncated"},
        {"other transport version", interfaceFile(),
         [](std::string b) {
             b[12] = static_cast<char>(b[12] + 1);
             return b;
         },
         "transport version"},
    };
    for (const Damage& d : cases) {
        SCOPED_TRACE(d.what);
        overwrite(d.file, d.damage(slurp(d.file)));
        const CliRun r = solve();
        EXPECT_EQ(r.exitCode, 0) << r.err;
        const std::vector<std::string> l = lines(r.err);
        ASSERT_EQ(l.size(), 1u) << r.err;
        EXPECT_TRUE(l[0].starts_with("mrt: " + d.file + ": ")) << l[0];
        EXPECT_NE(l[0].find(d.says), std::string::npos) << l[0];
        EXPECT_TRUE(l[0].ends_with("; recomputing")) << l[0];
        // The recomputed result is the same as before, and the file was repaired.
        EXPECT_EQ(mrt::Json::parse(r.out)["power"], expected);
        const CliRun again = solve();
        EXPECT_EQ(again.err, "") << "the recompute must have replaced the bad file";
    }
}
