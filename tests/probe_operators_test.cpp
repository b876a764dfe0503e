// Probe operators (ProbeOperators.h): what a probe sees of its module and through its
// openings covers the whole sphere exactly once, and the operators go through the cache
// like the rest.
#include "TestCache.h"
#include "mrt/precompute/ProbeOperators.h"
#include "TestCache.h"
#include "mrt/runtime/SphericalHarmonics.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

constexpr int kResolution = 4;

std::string tempDir(const char* name) {
    return (fs::temp_directory_path() /
            (std::string("mrt-probe-ops-") + name + "-" + std::to_string(getpid())))
        .string();
}

/// One cache (interface operators take a second) for the whole program.
ModuleCache& sharedCache() {
    static const std::string dir = test::cacheDir("defaults-r4");
    static ModuleCache cache = [] {
        PrecomputeSettings s;
        s.resolution = kResolution;
        return ModuleCache(dir, s);
    }();
    // No cleanup here: under ctest the folder is shared with the other test processes, and
    // test::cacheDir() removes its private folders itself.
    return cache;
}

Sh9 probeSh(const Eigen::VectorXd& all, int probe) {
    Sh9 sh;
    for (int i = 0; i < kShCount; ++i)
        sh[i] = all(probe * kShCount + i);
    return sh;
}

const Vec3 kNormals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

} // namespace

TEST(ProbeOperators, UniformRadianceEverywhereGivesItsIrradiance) {
    // Furnace: every surface at radiosity 1 and every opening letting in radiance 1 / pi (the
    // same radiance) from every direction: each probe sees radiance 1 / pi over the whole
    // sphere, so E(n) = 1 for every normal. The only error is the solid-angle quadrature
    // (pieces of 1/64 of the cell seen from >= 1/6 of it: about 1e-3).
    const ProbeSettings settings;
    const PrecomputeSettings pre = sharedCache().settings();
    const InterfaceSettings& is = pre.interfaces;
    for (ModuleType type : kAllModuleTypes) {
        const ModuleMesh mesh(type, kResolution, pre.cellSize);
        const auto ops = probeOperators(sharedCache(), settings);
        const ProbeTypeOperators& t = ops->types[static_cast<int>(type)];
        Eigen::VectorXd sh = t.shFromRadiosity * Eigen::VectorXd::Ones(t.shFromRadiosity.cols());
        for (Side side : kAllSides)
            if (openSidesAtRotation0(type).has(side))
                sh += computeProbeFieldBinOperator(pre.cellSize, side, is, settings) *
                      Eigen::VectorXd::Constant(is.binCount(), 1 / std::numbers::pi);
        double worst = 0;
        for (int p = 0; p < ops->probesPerCell(); ++p)
            for (const Vec3& n : kNormals)
                worst = std::max(worst, std::abs(shIrradiance(probeSh(sh, p), n) - 1));
        EXPECT_LT(worst, 2e-3) << moduleTypeName(type);
    }
}

TEST(ProbeOperators, OwnSurfacesOfAClosedCubeSumToTheirSolidAngle) {
    // The centre probe of a dead end (grid 3 has one) sees its five faces: 5/6 of the
    // sphere. At radiosity 1 (radiance 1 / pi) over solid angle Omega,
    // E_00 = A_0 (1 / pi) Omega Y_00 = Omega Y_00.
    ProbeSettings three;
    three.grid = 3;
    const auto ops = probeOperators(sharedCache(), three);
    const ProbeTypeOperators& t = ops->types[static_cast<int>(ModuleType::DeadEnd)];
    const Eigen::VectorXd sh = t.shFromRadiosity * Eigen::VectorXd::Ones(t.shFromRadiosity.cols());
    const int centre = probeSlot(1, 1, 1, 3);
    const double y00 = shBasis({0, 0, 1})[0];
    // Radiance 1 / pi over solid angle Omega: E_00 = pi * (1 / pi) * Omega * Y_00.
    const double omega = sh(centre * kShCount) / y00;
    EXPECT_NEAR(omega / (4 * std::numbers::pi), 5.0 / 6.0, 1e-3);
}

TEST(ProbeOperators, CacheFileRoundTripsAndRejectsCorruption) {
    const std::string dir = tempDir("cache");
    fs::remove_all(dir);
    PrecomputeSettings s;
    s.resolution = kResolution;
    ModuleCache cache(dir, s);
    // Reuse the interface operators of the shared cache's folder: same settings, same file.
    fs::create_directories(dir);
    sharedCache().interfaces();
    fs::copy_file(sharedCache().interfacePath(), cache.interfacePath());
    const ProbeSettings settings;
    const auto computed = probeOperators(cache, settings);
    const std::string path = probeOperatorPath(cache, settings);
    EXPECT_EQ(fs::path(path).filename(), "probes-r4.mrtc");
    ASSERT_TRUE(fs::exists(path));
    const auto key = probeOperatorKey(cache.settings(), settings);
    auto read = readProbeOperatorFile(path, key);
    ASSERT_TRUE(read) << read.error();
    for (int t = 0; t < kModuleTypeCount; ++t) {
        EXPECT_EQ(read->types[t].shFromRadiosity, computed->types[t].shFromRadiosity);
        for (int e = 0; e < 4; ++e)
            EXPECT_EQ(read->types[t].shFromField[e], computed->types[t].shFromField[e]);
    }
    // Another key is stale; a flipped byte is corrupt.
    EXPECT_FALSE(readProbeOperatorFile(path, key + 1));
    {
        std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(1000);
        f.put('\x5a');
    }
    auto corrupt = readProbeOperatorFile(path, key);
    ASSERT_FALSE(corrupt);
    EXPECT_NE(corrupt.error().find("checksum"), std::string::npos) << corrupt.error();
    // Another grid gets its own file.
    ProbeSettings three;
    three.grid = 3;
    EXPECT_EQ(fs::path(probeOperatorPath(cache, three)).filename(), "probes-r4-g3-i167.mrtc");
    fs::remove_all(dir);
}
