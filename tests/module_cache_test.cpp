// The module cache: a round trip is exact, and every kind of bad file is detected, reported
// in one line and recomputed (never used, never a crash).
#include "mrt/precompute/ModuleCache.h"
#include "mrt/util/AtomicFile.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

/// A small, fast precompute: a cross at resolution 3 with a few samples, and 16 rays per
/// interface bin instead of 1296 (these tests are about files, not about light: the
/// interface operators were most of their 17-37 s each under the sanitizers).
PrecomputeSettings smallSettings() {
    PrecomputeSettings s;
    s.resolution = 3;
    s.prior.samples = 200;
    s.basis.kMax = 12;
    s.interfaces.raysPerBin = 2;
    return s;
}

ModuleVariant colouredCross() {
    ModuleVariant v;
    v.type = ModuleType::Cross;
    v.materials.floor = {0.7, 0.3, 0.2};
    return v;
}

class ModuleCacheTest : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = (fs::temp_directory_path() /
                 ("mrt-cache-test-" + std::to_string(getpid()) + "-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name()))
                    .string();
        fs::remove_all(m_dir);
    }
    void TearDown() override { fs::remove_all(m_dir); }

    /// Fill the cache folder once and return the file and the module as computed.
    std::string fill() {
        ModuleCache cache(m_dir, smallSettings());
        m_original = cache.get(colouredCross());
        EXPECT_EQ(cache.stats().computed, 1);
        return cache.pathFor(colouredCross());
    }

    /// Open a fresh cache on the folder, fetch the variant, and return the log lines.
    std::vector<std::string> reload(ModuleCache::Stats* stats,
                                    PrecomputeSettings settings = smallSettings()) {
        ModuleCache cache(m_dir, settings);
        std::vector<std::string> lines;
        m_reloaded = cache.get(colouredCross(), [&](const std::string& l) { lines.push_back(l); });
        *stats = cache.stats();
        return lines;
    }

    static void expectSame(const PrecomputedModule& a, const PrecomputedModule& b) {
        ASSERT_EQ(a.channelCount(), b.channelCount());
        for (int c = 0; c < a.channelCount(); ++c)
            for (BasisType t : kAllBasisTypes) {
                EXPECT_EQ(a.basis(c, t).directFromCoeff, b.basis(c, t).directFromCoeff);
                EXPECT_EQ(a.basis(c, t).indirectFromCoeff, b.basis(c, t).indirectFromCoeff);
                EXPECT_EQ(a.basis(c, t).coeffFromDirect, b.basis(c, t).coeffFromDirect);
            }
    }

    std::string m_dir;
    std::shared_ptr<const PrecomputedModule> m_original, m_reloaded;
};

std::string slurp(const std::string& path) { return *readFile(path); }

void overwrite(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

} // namespace

TEST_F(ModuleCacheTest, RoundTripIsExactAndLoadsWithoutRecomputing) {
    fill();
    ModuleCache::Stats stats;
    EXPECT_TRUE(reload(&stats).empty());
    EXPECT_EQ(stats.loaded, 1);
    EXPECT_EQ(stats.computed, 0);
    EXPECT_FALSE(m_reloaded->grey);
    expectSame(*m_original, *m_reloaded);
}

TEST_F(ModuleCacheTest, FlippedByteIsDetectedAndRecomputed) {
    const std::string path = fill();
    std::string bytes = slurp(path);
    bytes[bytes.size() / 2] ^= 0x10; // inside the payload
    overwrite(path, bytes);
    ModuleCache::Stats stats;
    const auto lines = reload(&stats);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("checksum"), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find(path), std::string::npos) << lines[0];
    EXPECT_EQ(stats.rejected, 1);
    EXPECT_EQ(stats.computed, 1);
    expectSame(*m_original, *m_reloaded);
    // The recomputed file replaced the bad one.
    EXPECT_TRUE(readCacheFile(path, precomputeKey(colouredCross(), smallSettings())));
}

TEST_F(ModuleCacheTest, TruncatedFileIsDetectedAndRecomputed) {
    const std::string path = fill();
    const std::string bytes = slurp(path);
    for (std::size_t size : {std::size_t{0}, std::size_t{20}, bytes.size() - 1}) {
        overwrite(path, bytes.substr(0, size));
        ModuleCache::Stats stats;
        const auto lines = reload(&stats);
        ASSERT_EQ(lines.size(), 1u) << size;
        EXPECT_NE(lines[0].find("truncated"), std::string::npos) << lines[0];
        EXPECT_EQ(stats.computed, 1);
        expectSame(*m_original, *m_reloaded);
    }
}

TEST_F(ModuleCacheTest, OtherFormatVersionIsDetectedAndRecomputed) {
    const std::string path = fill();
    std::string bytes = slurp(path);
    bytes[8] = static_cast<char>(kCacheFormatVersion + 1); // format version, little-endian
    overwrite(path, bytes);
    ModuleCache::Stats stats;
    const auto lines = reload(&stats);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("format version"), std::string::npos) << lines[0];
    EXPECT_EQ(stats.computed, 1);

    bytes = slurp(path);
    bytes[12] = static_cast<char>(kTransportVersion + 1); // transport version
    overwrite(path, bytes);
    const auto lines2 = reload(&stats);
    ASSERT_EQ(lines2.size(), 1u);
    EXPECT_NE(lines2[0].find("transport version"), std::string::npos) << lines2[0];
    EXPECT_EQ(stats.computed, 1);
}

TEST_F(ModuleCacheTest, OtherKeyIsDetectedAndRecomputed) {
    // Same variant and file name, other prior: the file is stale.
    fill();
    PrecomputeSettings other = smallSettings();
    other.basis.kMax = 6;
    ModuleCache::Stats stats;
    const auto lines = reload(&stats, other);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("stale"), std::string::npos) << lines[0];
    EXPECT_EQ(stats.computed, 1);
    EXPECT_EQ(m_reloaded->basis(0, BasisType::Hybrid).kMax(), 6);
}

TEST_F(ModuleCacheTest, GarbageAndUnwritableFoldersNeverCrash) {
    const std::string path = fill();
    overwrite(path, std::string(4096, 'x'));
    ModuleCache::Stats stats;
    auto lines = reload(&stats);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("not an mrt cache file"), std::string::npos) << lines[0];

    // A folder that cannot be created (a file stands in the way): computed, kept in memory,
    // one line per file says so (the interface operators and the variant).
    const std::string blocker = m_dir + "/blocker";
    overwrite(blocker, "x");
    ModuleCache cache(blocker + "/sub", smallSettings());
    lines.clear();
    const auto module = cache.get(colouredCross(), [&](const std::string& l) { lines.push_back(l); });
    ASSERT_TRUE(module);
    ASSERT_EQ(lines.size(), 2u);
    for (const std::string& line : lines)
        EXPECT_NE(line.find("memory only"), std::string::npos) << line;
}

TEST_F(ModuleCacheTest, InterfaceOperatorsAreCachedAndCheckedToo) {
    fill();
    ModuleCache first(m_dir, smallSettings());
    const auto ops = first.interfaces();
    EXPECT_TRUE(first.stats().interfacesLoaded);
    const std::string path = first.interfacePath();
    std::string bytes = slurp(path);
    bytes[bytes.size() - 9] ^= 0x01;
    overwrite(path, bytes);
    ModuleCache second(m_dir, smallSettings());
    std::vector<std::string> lines;
    const auto again = second.interfaces([&](const std::string& l) { lines.push_back(l); });
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("checksum"), std::string::npos) << lines[0];
    EXPECT_TRUE(second.stats().interfacesComputed);
    EXPECT_EQ(again->fieldBasis, ops->fieldBasis);
    EXPECT_EQ(again->through[1], ops->through[1]);
}

TEST(ModuleCacheKey, ChangesWithEverythingThePrecomputeDependsOn) {
    const PrecomputeSettings base = smallSettings();
    const ModuleVariant v = colouredCross();
    const auto key = precomputeKey(v, base);
    EXPECT_EQ(key, precomputeKey(v, base)); // stable
    auto changed = [&](auto edit) {
        PrecomputeSettings s = base;
        ModuleVariant w = v;
        edit(s, w);
        return precomputeKey(w, s) != key;
    };
    EXPECT_TRUE(changed([](auto& s, auto&) { s.resolution = 4; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.cellSize = 3; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.prior.samples = 201; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.basis.kMax = 13; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.basis.truncation = 1e-10; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.interfaces.basis = 31; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.interfaces.positions = 5; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.interfaces.directions = 5; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.interfaces.raysPerBin = 3; }));
    EXPECT_TRUE(changed([](auto&, auto& w) { w.materials.wall.z = 0.51; }));
    EXPECT_TRUE(changed([](auto&, auto& w) { w.type = ModuleType::Tee; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.bounces = 20; }));
    EXPECT_TRUE(changed([](auto& s, auto&) { s.bounces = 1; }));
    EXPECT_FALSE(changed([](auto& s, auto&) { s.bounces = 0; })); // every bounce: the default
}

// The interface operators are shared by every variant and basis size: their key follows the
// settings they are computed from and nothing else.
TEST(ModuleCacheKey, InterfaceKeyFollowsOnlyTheInterfaceSettings) {
    const PrecomputeSettings base = smallSettings();
    const auto key = interfaceKey(base);
    auto changed = [&](auto edit) {
        PrecomputeSettings s = base;
        edit(s);
        return interfaceKey(s) != key;
    };
    EXPECT_TRUE(changed([](auto& s) { s.resolution = 4; }));
    EXPECT_TRUE(changed([](auto& s) { s.cellSize = 3; }));
    EXPECT_TRUE(changed([](auto& s) { s.interfaces.positions = 5; }));
    EXPECT_TRUE(changed([](auto& s) { s.interfaces.directions = 5; }));
    EXPECT_TRUE(changed([](auto& s) { s.interfaces.basis = 31; }));
    EXPECT_TRUE(changed([](auto& s) { s.interfaces.raysPerBin = 3; }));
    EXPECT_FALSE(changed([](auto& s) { s.basis.kMax = 13; }));
    EXPECT_FALSE(changed([](auto& s) { s.basis.truncation = 1e-10; }));
    EXPECT_FALSE(changed([](auto& s) { s.bounces = 20; }));
}
