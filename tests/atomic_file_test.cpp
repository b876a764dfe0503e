#include "mrt/util/AtomicFile.h"

#include <gtest/gtest.h>

#include <chrono>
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

} // namespace
} // namespace mrt
