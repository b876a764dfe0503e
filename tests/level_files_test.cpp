#include "mrt/level/LevelFiles.h"

#include "mrt/level/LevelIO.h"
#include "mrt/level/LevelWarnings.h"
#include "mrt/util/AtomicFile.h"

#include "TestLevels.h"

#include <gtest/gtest.h>

#include <filesystem>

#include <unistd.h>

namespace mrt {
namespace {

namespace fs = std::filesystem;

class LevelFilesTest : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = fs::path(::testing::TempDir()) /
                ("mrt_level_files_" + std::to_string(::getpid()) + "_" +
                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
        m_path = (m_dir / "room.json").string();
    }
    void TearDown() override { fs::remove_all(m_dir); }

    fs::path m_dir;
    std::string m_path;
};

TEST_F(LevelFilesTest, SaveKeepsTheReplacedFileAsBak) {
    Level first = test::closedRoom(0.5);
    first.extra["author"] = "someone";
    ASSERT_TRUE(saveLevelWithBackup(first, m_path).ok());
    EXPECT_FALSE(fs::exists(backupPath(m_path))) << "nothing was replaced";

    Level second = first;
    second.name = "second";
    ASSERT_TRUE(saveLevelWithBackup(second, m_path).ok());
    EXPECT_EQ(backupPath(m_path), m_path + ".bak");
    Result<Level> bak = loadLevel(backupPath(m_path));
    ASSERT_TRUE(bak.ok()) << bak.error();
    EXPECT_TRUE(*bak == first);
    Result<Level> now = loadLevel(m_path);
    ASSERT_TRUE(now.ok()) << now.error();
    EXPECT_TRUE(*now == second);

    // The .bak is the previous file byte for byte, even one this build could not read.
    ASSERT_TRUE(writeFileAtomically(m_path, "hand-edited, not JSON").ok());
    ASSERT_TRUE(saveLevelWithBackup(first, m_path).ok());
    EXPECT_EQ(*readFile(backupPath(m_path)), "hand-edited, not JSON");
}

TEST_F(LevelFilesTest, AutosaveIsOfferedUntilSavedOrDiscarded) {
    const Level saved = test::closedRoom(0.5);
    ASSERT_TRUE(saveLevelWithBackup(saved, m_path).ok());
    Result<std::optional<Level>> none = findRecovery(m_path);
    ASSERT_TRUE(none.ok()) << none.error();
    EXPECT_FALSE(none->has_value());

    // The editor autosaves an edited level; the session then ends without saving.
    Level edited = saved;
    edited.lights[0].position = {6, 2, 2};
    ASSERT_TRUE(writeAutosave(edited, m_path).ok());
    EXPECT_TRUE(fs::exists(autosavePath(m_path)));
    Result<std::optional<Level>> found = findRecovery(m_path);
    ASSERT_TRUE(found.ok()) << found.error();
    ASSERT_TRUE(found->has_value());
    EXPECT_TRUE(**found == edited);

    // An autosave equal to the saved file is nothing to recover.
    ASSERT_TRUE(writeAutosave(saved, m_path).ok());
    EXPECT_FALSE(findRecovery(m_path)->has_value());

    // A level never saved: its autosave is recovered.
    const std::string fresh = (m_dir / "new.json").string();
    ASSERT_TRUE(writeAutosave(edited, fresh).ok());
    EXPECT_TRUE(findRecovery(fresh)->has_value());

    ASSERT_TRUE(discardAutosave(fresh).ok());
    EXPECT_FALSE(fs::exists(autosavePath(fresh)));
    EXPECT_TRUE(discardAutosave(fresh).ok()) << "discarding twice is fine";
    EXPECT_FALSE(findRecovery(fresh)->has_value());
}

TEST_F(LevelFilesTest, ABrokenAutosaveIsReportedNotRecovered) {
    ASSERT_TRUE(writeFileAtomically(autosavePath(m_path), "{\"format\": \"mrt-level\"").ok());
    Result<std::optional<Level>> found = findRecovery(m_path);
    ASSERT_FALSE(found.ok());
    EXPECT_NE(found.error().find("the autosave cannot be read"), std::string::npos);
    EXPECT_NE(found.error().find(autosavePath(m_path)), std::string::npos) << found.error();
}

/// Vertices of a level at resolution 8 from its module types alone: 81 per face, and a module
/// has the floor, the ceiling and one face per wall.
std::size_t verticesAtDefaultResolution(const Level& level) {
    std::size_t faces = 0;
    for (const Cell& c : level.cells)
        faces += 2 + (4 - static_cast<std::size_t>(openSidesAtRotation0(c.module).count()));
    return faces * 81;
}

TEST(SampleLevels, MazeAndCedecScaleLevelsAreValidAndClosed) {
    const std::string dir = std::string(MRT_SOURCE_DIR) + "/levels/";
    Result<Level> maze = loadLevel(dir + "maze32.json");
    ASSERT_TRUE(maze.ok()) << maze.error();
    EXPECT_EQ(maze->cells.size(), 32u * 32u);
    EXPECT_EQ(verticesAtDefaultResolution(*maze), 325458u);
    EXPECT_TRUE(levelWarnings(*maze).empty());

    Result<Level> cedec = loadLevel(dir + "cedec_scale.json");
    ASSERT_TRUE(cedec.ok()) << cedec.error();
    EXPECT_EQ(cedec->cells.size(), 36u);
    EXPECT_TRUE(levelWarnings(*cedec).empty());
    // The count from module types is the mesh's: about the CEDEC demo's 10 800.
    EXPECT_EQ(verticesAtDefaultResolution(*cedec), 10854u);
    EXPECT_EQ(LevelMesh(*cedec, kDefaultResolution).vertices().size(), 10854u);
}

} // namespace
} // namespace mrt
