#include "mrt/util/AtomicFile.h"

#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace mrt {
namespace {

namespace fs = std::filesystem;

/// A fresh, empty folder for one test, removed afterwards.
class AtomicFileTest : public ::testing::Test {
protected:
    void SetUp() override {
        const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
        m_dir = fs::path(::testing::TempDir()) /
                ("mrt_atomic_file_" + std::to_string(::getpid()) + "_" + info->name());
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
    }
    void TearDown() override { fs::remove_all(m_dir); }

    std::vector<std::string> fileNames() const {
        std::vector<std::string> names;
        for (const fs::directory_entry& entry : fs::directory_iterator(m_dir))
            names.push_back(entry.path().filename().string());
        return names;
    }

    fs::path m_dir;
};

TEST_F(AtomicFileTest, WritesAndReadsBack) {
    std::string path = (m_dir / "a.txt").string();
    std::string contents = std::string("line one\nline two\n") + '\0' + "binary tail";
    Status written = writeFileAtomically(path, contents);
    ASSERT_TRUE(written.ok()) << written.error();
    Result<std::string> read = readFile(path);
    ASSERT_TRUE(read.ok()) << read.error();
    EXPECT_EQ(*read, contents);

    ASSERT_TRUE(writeFileAtomically(path, "").ok());
    EXPECT_EQ(*readFile(path), "");
}

TEST_F(AtomicFileTest, ReplacingLeavesNoTemporaryFile) {
    std::string path = (m_dir / "a.txt").string();
    ASSERT_TRUE(writeFileAtomically(path, "first version, quite a bit longer").ok());
    ASSERT_TRUE(writeFileAtomically(path, "second").ok());
    EXPECT_EQ(*readFile(path), "second");
    EXPECT_EQ(fileNames(), std::vector<std::string>{"a.txt"});
}

TEST_F(AtomicFileTest, ReplacingKeepsPermissions) {
    std::string path = (m_dir / "a.txt").string();
    ASSERT_TRUE(writeFileAtomically(path, "first").ok());
    fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write);
    ASSERT_TRUE(writeFileAtomically(path, "second").ok());
    EXPECT_EQ(fs::status(path).permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write);
}

TEST_F(AtomicFileTest, WriteIntoMissingFolderFailsNamingThePath) {
    std::string path = (m_dir / "no_such_folder" / "a.txt").string();
    Status written = writeFileAtomically(path, "x");
    ASSERT_FALSE(written.ok());
    EXPECT_NE(written.error().find(path), std::string::npos) << written.error();
    EXPECT_NE(written.error().find("No such file or directory"), std::string::npos)
        << written.error();
    EXPECT_TRUE(fileNames().empty());
}

TEST_F(AtomicFileTest, ReadMissingFileFailsNamingIt) {
    std::string path = (m_dir / "missing.txt").string();
    Result<std::string> read = readFile(path);
    ASSERT_FALSE(read.ok());
    EXPECT_EQ(read.error(), "cannot open " + path + ": No such file or directory");
}

// A child process replaces a small file with a large one and is SIGKILLed part way through.
// Whenever it dies, the target must hold exactly the old or exactly the new contents.
TEST_F(AtomicFileTest, KilledWriterLeavesOldOrNewFile) {
    const std::string path = (m_dir / "level.json").string();
    const std::string oldContents = "{\"old\": true}\n";
    std::string newContents(64 << 20, '\0');
    for (std::size_t i = 0; i < newContents.size(); ++i)
        newContents[i] = static_cast<char>('a' + i % 26);

    int killedEarly = 0;
    const int delaysMs[] = {0, 1, 2, 3, 5, 8, 12, 16, 20, 1000};
    for (int delayMs : delaysMs) {
        SCOPED_TRACE("kill after " + std::to_string(delayMs) + " ms");
        ASSERT_TRUE(writeFileAtomically(path, oldContents).ok());

        pid_t child = ::fork();
        ASSERT_GE(child, 0) << "fork failed";
        if (child == 0) {
            // _exit, so the child runs no gtest teardown and no static destructors.
            Status written = writeFileAtomically(path, newContents);
            ::_exit(written.ok() ? 0 : 1);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(delayMs));
        ::kill(child, SIGKILL);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);

        Result<std::string> read = readFile(path);
        ASSERT_TRUE(read.ok()) << read.error();
        bool isOld = *read == oldContents;
        bool isNew = *read == newContents;
        EXPECT_TRUE(isOld || isNew) << "partial file of " << read->size() << " bytes";
        if (WIFEXITED(status)) {
            EXPECT_EQ(WEXITSTATUS(status), 0) << "the child's write failed";
            EXPECT_TRUE(isNew) << "the child finished, so the new file must be in place";
        } else if (isOld) {
            ++killedEarly;
        }

        // A killed writer leaves its "<path>.tmp-<pid>" behind; remove it.
        for (const std::string& name : fileNames())
            if (name.starts_with("level.json.tmp-"))
                fs::remove(m_dir / name);
        EXPECT_EQ(fileNames(), std::vector<std::string>{"level.json"});
    }
    // The test only means something if some kills landed during the write.
    EXPECT_GT(killedEarly, 0);
}

/// What a series of SIGKILLs during a save left behind.
struct KillOutcomes {
    int old = 0, fresh = 0, midWrite = 0; ///< midWrite: a temporary file was left (killed in it)
};

/// Fork children that run `save`, SIGKILL each after a delay swept over [from, to] (counted
/// from the moment the child's temporary file appears when `afterTemporary`, else from the
/// fork), and check with `check` that the target holds a loadable old or new version every
/// time. Stops after `wantMidWrite` kills landed while the temporary file existed, or after
/// `maxTries`.
KillOutcomes killDuringSaves(const fs::path& dir, const std::string& name,
                             const std::function<void()>& restoreOld,
                             const std::function<bool()>& save,
                             const std::function<int()>& check, std::chrono::microseconds from,
                             std::chrono::microseconds to, int wantMidWrite, int maxTries,
                             bool afterTemporary = false) {
    KillOutcomes out;
    for (int attempt = 0; attempt < maxTries && out.midWrite < wantMidWrite; ++attempt) {
        restoreOld();
        // A sweep with a golden-ratio stride, so successive tries cover the window evenly.
        const double t = std::fmod(attempt * 0.6180339887, 1.0);
        const auto delay = from + std::chrono::microseconds(static_cast<long>(
                                      t * static_cast<double>((to - from).count())));
        pid_t child = ::fork();
        if (child < 0) {
            ADD_FAILURE() << "fork failed";
            return out;
        }
        if (child == 0)
            ::_exit(save() ? 0 : 1);
        if (afterTemporary) {
            // Wait (up to 30 s) until the child has opened its temporary file: it is writing.
            const std::string tmp = (dir / name).string() + ".tmp-" + std::to_string(child);
            const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(30);
            auto running = [child] {
                siginfo_t info{};
                return ::waitid(P_PID, static_cast<id_t>(child), &info,
                                WEXITED | WNOHANG | WNOWAIT) == 0 &&
                       info.si_pid == 0;
            };
            while (!fs::exists(tmp) && std::chrono::steady_clock::now() < giveUp && running())
                std::this_thread::yield();
        }
        std::this_thread::sleep_for(delay);
        ::kill(child, SIGKILL);
        int status = 0;
        ::waitpid(child, &status, 0);
        bool leftTemporary = false;
        for (const fs::directory_entry& e : fs::directory_iterator(dir))
            if (e.path().filename().string().starts_with(name + ".tmp-")) {
                leftTemporary = true;
                fs::remove(e.path());
            }
        const int version = check(); // 0 old, 1 new, -1 neither (or not loadable)
        EXPECT_NE(version, -1) << "after a kill at " << delay.count() << " us";
        if (version == -1)
            return out;
        if (WIFEXITED(status))
            EXPECT_EQ(version, 1) << "the child finished, so the new version must be in place";
        out.old += version == 0;
        out.fresh += version == 1;
        out.midWrite += leftTemporary;
    }
    return out;
}

template <typename F> std::chrono::microseconds timed(F&& f) {
    const auto start = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() -
                                                                 start);
}

// Rows of the 256-wide level the next test saves: 3.9 MB of JSON, whose write lasts about
// 15 ms. Every try serializes it once, 0.38 s here, but 5.4 s under AddressSanitizer, where
// forking costs too: there an eighth of it, whose write still lasts milliseconds.
#if defined(__SANITIZE_ADDRESS__) // GCC's way to say it
#define MRT_TEST_UNDER_ASAN
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) // clang's
#define MRT_TEST_UNDER_ASAN
#endif
#endif
#if defined(MRT_TEST_UNDER_ASAN)
constexpr int kKilledLevelRows = 32;
#else
constexpr int kKilledLevelRows = 250;
#endif

// A child saves a large level over a small one through saveLevel (serialize, write, fsync,
// rename) and is SIGKILLed during the write; the level file left must load and be exactly
// the old level or exactly the new one.
TEST_F(AtomicFileTest, KilledLevelSaveLeavesTheOldLevelLoadable) {
    const std::string path = (m_dir / "level.json").string();
    Level oldLevel;
    oldLevel.name = "old";
    oldLevel.cells.push_back(Cell{});
    Level newLevel;
    newLevel.name = "new";
    newLevel.settings["resolution"] = 1;
    for (int z = 0; z < kKilledLevelRows; ++z)
        for (int x = 0; x < 256; ++x) {
            Cell c;
            c.x = x;
            c.z = z;
            c.module = kAllModuleTypes[(x + z) % kModuleTypeCount];
            c.rotation = 90 * (x % 4);
            newLevel.cells.push_back(c);
        }
    // The write starts after serializing (most of the time) and lasts about as long as a
    // plain atomic write of the text: kill within that window after the temporary appears.
    const auto total = timed([&] { ASSERT_TRUE(saveLevel(newLevel, path).ok()); });
    const std::string text = *readFile(path);
    const auto write = timed([&] { ASSERT_TRUE(writeFileAtomically(path, text).ok()); });
    const KillOutcomes o = killDuringSaves(
        m_dir, "level.json", [&] { ASSERT_TRUE(saveLevel(oldLevel, path).ok()); },
        [&] { return saveLevel(newLevel, path).ok(); },
        [&] {
            const Result<Level> loaded = loadLevel(path);
            if (!loaded)
                return -1;
            return *loaded == oldLevel ? 0 : (*loaded == newLevel ? 1 : -1);
        },
        std::chrono::microseconds(0), write + std::chrono::microseconds(500), 3, 40, true);
    std::printf("level save of %zu bytes (%lld us, write %lld us): %d kills left the old level, "
                "%d the new one, %d landed mid-write\n",
                text.size(), static_cast<long long>(total.count()),
                static_cast<long long>(write.count()), o.old, o.fresh, o.midWrite);
    EXPECT_GT(o.midWrite, 0) << "no kill landed while the file was being written";
    EXPECT_EQ(fileNames(), std::vector<std::string>{"level.json"});
}

// The same for a module cache file: a killed writer leaves the previous cache file, which
// still passes every check and loads.
TEST_F(AtomicFileTest, KilledCacheWriteLeavesTheOldCacheLoadable) {
    const std::string path = (m_dir / "cross-r8-test.mrtc").string();
    auto module = [](int n, int k, double fill) {
        PrecomputedModule m;
        m.variant.type = ModuleType::Cross;
        m.grey = true;
        m.vertexCount = n;
        for (std::size_t b = 0; b < kBasisTypeCount; ++b) {
            ModuleBasis& basis = m.bases[0][b];
            basis.type = kAllBasisTypes[b];
            basis.directFromCoeff = Eigen::MatrixXd::Constant(n, k, fill);
            basis.indirectFromCoeff = Eigen::MatrixXd::Constant(n, k, fill);
            basis.coeffFromDirect = Eigen::MatrixXd::Constant(k, n, fill);
            basis.singularValues = Eigen::VectorXd::Constant(k, fill);
            basis.area = Eigen::VectorXd::Constant(n, 0.25);
        }
        return m;
    };
    const PrecomputedModule oldModule = module(20, 4, 1.0), newModule = module(4000, 64, 2.0);
    constexpr std::uint64_t kKey = 42;
    const auto total = timed([&] { ASSERT_TRUE(writeCacheFile(path, newModule, kKey).ok()); });
    const KillOutcomes o = killDuringSaves(
        m_dir, "cross-r8-test.mrtc",
        [&] { ASSERT_TRUE(writeCacheFile(path, oldModule, kKey).ok()); },
        [&] { return writeCacheFile(path, newModule, kKey).ok(); },
        [&] {
            const Result<PrecomputedModule> read = readCacheFile(path, kKey);
            if (!read)
                return -1;
            return read->vertexCount == 20 ? 0 : (read->vertexCount == 4000 ? 1 : -1);
        },
        std::chrono::microseconds(0), total, 3, 40, true);
    std::printf("cache write (%lld us): %d kills left the old file, %d the new one, %d landed "
                "mid-write\n",
                static_cast<long long>(total.count()), o.old, o.fresh, o.midWrite);
    EXPECT_GT(o.midWrite, 0) << "no kill landed while the file was being written";
    EXPECT_EQ(fileNames(), std::vector<std::string>{"cross-r8-test.mrtc"});
}

} // namespace
} // namespace mrt
