// Random levels: over a thousand random layouts with random lights, materials and MRT
// settings, each relit by MRT at resolution 2. Everywhere: no NaN or Inf; indirect irradiance
// never below -epsilon (basis truncation makes small negatives, see kNegativeBound); total
// indirect power never above the closed-enclosure bound rho_max / (1 - rho_max) x direct power,
// per channel; and on a subset of small levels, MRT within a bound of the reference solve.
// Deterministic: fixed seeds, so a failure names a layout that reproduces.
#include "TestLevels.h"

#include "mrt/level/AutoTile.h"
#include "mrt/level/LevelWarnings.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightingError.h"
#include "mrt/runtime/MrtSolver.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <array>
#include <random>
#include <map>
#include <set>
#include <unistd.h>

using namespace mrt;

namespace {

constexpr int kResolution = 2;
/// Layouts per test case; four cases run in parallel under ctest.
constexpr int kLayoutsPerCase = 260;
/// Every n-th small layout is also solved by the reference (at most kReferenceCells cells).
constexpr int kReferenceEvery = 5;
constexpr int kReferenceCells = 6;

/// Most negative total irradiance (direct + indirect) allowed, relative to the level's largest
/// total. Basis truncation (k < vertices) and the interface fields' compression are projections
/// that do not preserve positivity. Measured over the 1040 layouts: -3.8e-2 (resolution 2).
constexpr double kTotalNegativeBound = 0.06;
/// The same for indirect irradiance alone, relative to the largest indirect value: negative
/// lobes sit where the direct light is bright. Measured: -3.5e-1 at k 4 and 8, -1.8e-1 at k 16.
constexpr double kIndirectNegativeBound = 0.5;
/// Relative slack on the energy bound: the bound is an equality for a closed level of one
/// albedo, and MRT's own energy error may put it slightly above. Measured: 1.009.
constexpr double kEnergySlack = 0.02;
/// MRT (default settings) against the reference on the subset (48 levels of at most 6 cells,
/// resolution 2, no light on a surface). Measured worst: rel_rmse 0.296, |mean_bias| 0.092.
constexpr double kReferenceRmseBound = 0.5;
constexpr double kReferenceBiasBound = 0.25;

ModuleCache& sharedCache() { return test::sharedCache(kResolution); }

/// A few material sets, so the random levels share precomputed variants.
Materials palette(int i) {
    Materials m;
    switch (i % 5) {
    case 0: break; // the defaults: 0.6 / 0.7 / 0.5
    case 1: m.floor = m.ceiling = m.wall = {0.9, 0.9, 0.9}; break;
    case 2:
        m.floor = {0.2, 0.3, 0.4};
        m.ceiling = {0.8, 0.8, 0.8};
        m.wall = {0.7, 0.3, 0.2};
        break;
    case 3:
        m.floor = {0, 0, 0};
        m.ceiling = {0.95, 0.95, 0.95};
        m.wall = {0.95, 0.95, 0.95};
        break;
    case 4: m.floor = m.ceiling = m.wall = {0.05, 0.05, 0.05}; break;
    }
    return m;
}

struct Generated {
    Level level;
    MrtSettings settings;
    std::string description;
};

/// A random level: a painted random walk, auto-tiled (mostly closed), or random modules and
/// rotations in a box (openings onto walls and into the void: light escapes).
Generated randomLevel(std::uint32_t seed) {
    std::mt19937 rng(seed);
    auto uniform = [&](double lo, double hi) {
        return std::uniform_real_distribution<double>(lo, hi)(rng);
    };
    auto integer = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    Generated g;
    Level& level = g.level;
    level.materials = palette(integer(0, 4));
    const bool painted = integer(0, 2) > 0;
    const int target = integer(1, 14);
    if (painted) {
        std::set<std::pair<int, int>> cells;
        int x = 0, z = 0;
        cells.insert({x, z});
        for (int step = 0; step < 4 * target && static_cast<int>(cells.size()) < target; ++step) {
            const auto [dx, dz] = sideStep(static_cast<Side>(integer(0, 3)));
            x += dx;
            z += dz;
            cells.insert({x, z});
        }
        for (const auto& [cx, cz] : cells)
            level.cells.push_back(test::cell(cx, cz, ModuleType::DeadEnd, 0));
        for (Cell& c : level.cells) {
            const TileChoice t = autoTile(occupiedNeighbours(level, c.x, c.z));
            c.module = t.module;
            c.rotation = t.rotation;
        }
    } else {
        const int w = integer(1, 4), d = integer(1, 4);
        for (int cz = 0; cz < d; ++cz)
            for (int cx = 0; cx < w; ++cx)
                if (integer(0, 4) > 0 || level.cells.empty())
                    level.cells.push_back(test::cell(cx, cz, kAllModuleTypes[integer(0, 4)],
                                                     90 * integer(0, 3)));
    }
    for (Cell& c : level.cells)
        if (integer(0, 9) == 0)
            c.material.wall = palette(integer(0, 4)).wall;

    // Lights: inside random cells, sometimes exactly on a surface, vertex or corner, sometimes
    // outside every cell; point or spot; intensities over six orders of magnitude.
    const double s = level.cellSize;
    const int lights = integer(0, 4);
    for (int l = 0; l < lights; ++l) {
        const Cell& c = level.cells[integer(0, static_cast<int>(level.cells.size()) - 1)];
        Vec3 p{uniform(0, s), uniform(0, s), uniform(0, s)};
        switch (integer(0, 9)) {
        case 0: p.y = 0; break;                                      // on the floor
        case 1: p = {s / kResolution * integer(0, kResolution), 0,   // on a vertex
                     s / kResolution * integer(0, kResolution)}; break;
        case 2: p = {s * integer(0, 1), s * integer(0, 1), s * integer(0, 1)}; break; // corner
        case 3: p.x = s * integer(0, 1); break;                      // side plane
        default: break;
        }
        p = p + Vec3{c.x * s, 0, c.z * s};
        if (integer(0, 19) == 0)
            p = p + Vec3{0, 0, -100}; // far outside
        Light light = test::pointLight(p, {});
        const double base = std::pow(10.0, uniform(-3, 3));
        light.intensity = integer(0, 1) ? Vec3{base, base, base}
                                        : Vec3{base * uniform(0, 1), base * uniform(0, 1),
                                               base * uniform(0, 1)};
        if (integer(0, 3) == 0) {
            light.type = LightType::Spot;
            light.direction = normalize(Vec3{uniform(-1, 1), uniform(-1, 0.2), uniform(-1, 1)});
            light.outerAngle = uniform(5, 85);
            light.innerAngle = uniform(0, light.outerAngle);
        }
        level.lights.push_back(light);
    }

    g.settings.depth = integer(0, 3) == 0 ? integer(0, 1) : integer(2, 4);
    g.settings.k = std::array{4, 8, 16, 32}[integer(0, 3)];
    g.settings.basis = integer(0, 5) == 0 ? kAllBasisTypes[integer(1, 2)] : BasisType::Hybrid;
    char text[160];
    std::snprintf(text, sizeof text, "seed %u: %s, %zu cells, %zu lights, depth %d, k %d, %s",
                  seed, painted ? "painted" : "random modules", level.cells.size(),
                  level.lights.size(), g.settings.depth, g.settings.k,
                  basisTypeName(g.settings.basis));
    g.description = text;
    return g;
}

/// What the random runs measured, for the log.
struct Stats {
    int layouts = 0, references = 0;
    double worstNegative = 0;        ///< min indirect / max indirect
    double worstNegativeOfMean = 0;  ///< min indirect / area-mean indirect
    double worstTotalNegative = 0;   ///< min (direct + indirect) / max (direct + indirect)
    double worstEnergyRatio = 0;     ///< indirect power / bound, per channel
    double worstRmse = 0, worstBias = 0;
    int notConverged = 0;
    std::string worstNegativeLayout, worstEnergyLayout, worstReferenceLayout;
    std::map<int, double> worstNegativeByK; ///< min indirect / max indirect, per k
};

void runLayouts(std::uint32_t firstSeed, int count) {
    const auto start = std::chrono::steady_clock::now();
    Stats st;
    for (int n = 0; n < count; ++n) {
        Generated g = randomLevel(firstSeed + static_cast<std::uint32_t>(n));
        // The subset bounds MRT's accuracy for regular placements: a light on a surface, edge
        // or corner (within 1 % of the cell, the editor warns) makes a clamped spike whose
        // lit / shadowed vertices depend on round-off (a clang -O1 build measured rel_rmse 2.0
        // on its seed 3240: a spot light exactly on the level's outer east wall, which the
        // warnings then called "outside"; gcc -O3 0.3); those are bounded on every layout above
        // and by StabilityNumerics.LightsOnSurfacesVerticesInterfacesAndCorners.
        bool singularLight = false;
        for (const LevelWarning& w : levelWarnings(g.level))
            singularLight = singularLight || w.kind == WarningKind::LightInWall;
        const bool withReference = n % kReferenceEvery == 0 && !singularLight &&
                                   static_cast<int>(g.level.cells.size()) <= kReferenceCells;
        if (withReference) {
            // The subset runs the default settings (what the editor shows).
            g.settings = MrtSettings{};
            g.description += " -> reference subset: default MRT settings";
        }
        SCOPED_TRACE(g.description);
        const Level& level = g.level;
        const LevelMesh mesh(level, kResolution);
        RayScene scene(mesh);
        const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
        const MrtSolver solver(level, mesh, sharedCache(), g.settings);
        const MrtResult r = solver.relight(direct);
        ++st.layouts;
        st.notConverged += r.converged ? 0 : 1;

        // Finite everywhere.
        bool finite = true;
        for (std::size_t i = 0; i < direct.size(); ++i)
            for (int c = 0; c < 3; ++c)
                finite = finite && std::isfinite(direct[i][c]) && std::isfinite(r.indirect[i][c]) &&
                         direct[i][c] >= 0;
        ASSERT_TRUE(finite);
        for (const Eigen::VectorXf& w : r.coefficients)
            ASSERT_TRUE(w.allFinite());

        // Negatives, relative to the level's scale.
        double minInd = 0, maxInd = 0, minTot = 0, maxTot = 0, sumInd = 0, area = 0;
        Vec3 pd, pi, rhoMax;
        for (std::size_t i = 0; i < direct.size(); ++i) {
            const LevelVertex& v = mesh.vertices()[i];
            for (int c = 0; c < 3; ++c) {
                minInd = std::min(minInd, r.indirect[i][c]);
                maxInd = std::max(maxInd, r.indirect[i][c]);
                minTot = std::min(minTot, r.indirect[i][c] + direct[i][c]);
                maxTot = std::max(maxTot, r.indirect[i][c] + direct[i][c]);
                rhoMax[c] = std::max(rhoMax[c], v.albedo[c]);
            }
            sumInd += v.area * mean(r.indirect[i]);
            area += v.area;
            pd += direct[i] * v.area;
            pi += r.indirect[i] * v.area;
        }
        if (maxInd > 0) {
            if (minInd / maxInd < st.worstNegative)
                st.worstNegativeLayout = g.description;
            st.worstNegative = std::min(st.worstNegative, minInd / maxInd);
            st.worstNegativeByK[g.settings.k] =
                std::min(st.worstNegativeByK[g.settings.k], minInd / maxInd);
            if (sumInd > 0)
                st.worstNegativeOfMean = std::min(st.worstNegativeOfMean, minInd / (sumInd / area));
            EXPECT_GE(minInd, -kIndirectNegativeBound * maxInd);
        } else {
            EXPECT_GE(minInd, 0.0); // no indirect light: nothing may be negative either
        }
        if (maxTot > 0)
            st.worstTotalNegative = std::min(st.worstTotalNegative, minTot / maxTot);
        EXPECT_GE(minTot, -kTotalNegativeBound * maxTot);

        // Energy: never more indirect power than a closed enclosure of the brightest albedo.
        for (int c = 0; c < 3; ++c) {
            const double bound = rhoMax[c] / (1 - rhoMax[c]) * pd[c];
            if (bound > 0 && pi[c] / bound > st.worstEnergyRatio) {
                st.worstEnergyRatio = pi[c] / bound;
                st.worstEnergyLayout = g.description;
            }
            EXPECT_LE(pi[c], bound * (1 + kEnergySlack) + 1e-30) << "channel " << c;
        }

        // MRT against the reference on small levels (the reference is the costly part).
        if (withReference && pd.x + pd.y + pd.z > 0) {
            const TransferMatrix transfer(mesh, scene);
            ReferenceSettings rs;
            rs.tolerance = 1e-6;
            const ReferenceSolution ref =
                solveReference(transfer, test::albedos(mesh), direct, rs);
            const LightingError e = compareLighting(mesh, r.indirect, ref.indirect);
            if (e.referenceMean > 0) {
                ++st.references;
                if (e.relRmse > st.worstRmse)
                    st.worstReferenceLayout = g.description;
                st.worstRmse = std::max(st.worstRmse, e.relRmse);
                st.worstBias = std::max(st.worstBias, std::abs(e.meanBias));
                EXPECT_LT(e.relRmse, kReferenceRmseBound);
                EXPECT_LT(std::abs(e.meanBias), kReferenceBiasBound);
            }
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("random levels from seed %u: %d layouts (%d not converged in 100 iterations), "
                "%.1f s; worst indirect negative %.2e of max (%.2e of mean), worst total %.2e "
                "of max; worst indirect power %.3f of the enclosure bound; %d references: "
                "worst rel_rmse %.3f, worst |mean_bias| %.3f\n",
                firstSeed, st.layouts, st.notConverged, seconds, st.worstNegative,
                st.worstNegativeOfMean, st.worstTotalNegative, st.worstEnergyRatio,
                st.references, st.worstRmse, st.worstBias);
    std::printf("  worst negative: %s\n  worst energy: %s\n  worst reference: %s\n ",
                st.worstNegativeLayout.c_str(), st.worstEnergyLayout.c_str(),
                st.worstReferenceLayout.c_str());
    for (const auto& [k, worst] : st.worstNegativeByK)
        std::printf(" k %d: %.2e", k, worst);
    std::printf(" (worst indirect negative of max, by k)\n");
    EXPECT_GE(st.references, 5);
}

} // namespace

// Four cases of 260 layouts each: 1040 random levels.
TEST(RandomLevels, Seeds1000) { runLayouts(1000, kLayoutsPerCase); }
TEST(RandomLevels, Seeds2000) { runLayouts(2000, kLayoutsPerCase); }
TEST(RandomLevels, Seeds3000) { runLayouts(3000, kLayoutsPerCase); }
TEST(RandomLevels, Seeds4000) { runLayouts(4000, kLayoutsPerCase); }
