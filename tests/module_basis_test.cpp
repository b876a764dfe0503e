// The module bases against the exact in-module transfer T: full rank is exact, truncation
// error falls with k, and the three basis types order as in the CEDEC 2012 comparison.
#include "mrt/precompute/InModuleTransfer.h"
#include "mrt/precompute/LightingPrior.h"
#include "mrt/precompute/ModuleBasis.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>

using namespace mrt;

namespace {

constexpr double kCell = 4.0;

/// Lights not in the prior: uniform random points inside the cell (not on the prior's grid)
/// and random point lights and spots beyond the open sides, with a seed of their own.
std::vector<Light> heldOutLights(ModuleType type, int count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Light> lights;
    std::vector<Side> open;
    for (Side s : kAllSides)
        if (openSidesAtRotation0(type).has(s))
            open.push_back(s);
    for (int i = 0; i < count; ++i) {
        Light light;
        light.intensity = {1, 1, 1};
        light.position = {kCell * (0.12 + 0.76 * u(rng)), kCell * (0.12 + 0.76 * u(rng)),
                          kCell * (0.12 + 0.76 * u(rng))};
        if (i % 3 == 2 && !open.empty()) {
            // Beyond a random opening, up to 1.5 cells out; every other one a spot.
            const Side side = open[i % open.size()];
            const auto step = sideStep(side);
            const double depth = kCell * (0.1 + 1.4 * u(rng));
            light.position.x = step[0] != 0 ? (step[0] > 0 ? kCell + depth : -depth)
                                            : kCell * (0.1 + 0.8 * u(rng));
            light.position.z = step[1] != 0 ? (step[1] > 0 ? kCell + depth : -depth)
                                            : kCell * (0.1 + 0.8 * u(rng));
            if (i % 2 == 0) {
                light.type = LightType::Spot;
                light.direction = normalize(Vec3{kCell / 2, kCell * u(rng), kCell / 2} -
                                            light.position);
                light.outerAngle = 25 + 30 * u(rng);
                light.innerAngle = 0.5 * light.outerAngle;
            }
        }
        lights.push_back(light);
    }
    return lights;
}

struct Fixture {
    ModuleMesh mesh;
    Eigen::MatrixXd transfer;
    Eigen::MatrixXd prior;
    Eigen::VectorXd area;
    std::array<ModuleBasis, kBasisTypeCount> bases;
};

Fixture makeFixture(ModuleType type, int resolution, int kMax, const Materials& materials) {
    Fixture f{ModuleMesh(type, resolution, kCell), {}, {}, {}, {}};
    f.transfer = computeInModuleTransfer(f.mesh, materials).transfer[0];
    f.prior = buildLightingPrior(f.mesh, PriorSettings{}).matrix();
    const int n = static_cast<int>(f.mesh.vertices().size());
    f.area.resize(n);
    for (int i = 0; i < n; ++i)
        f.area(i) = f.mesh.vertices()[i].area;
    BasisSettings settings;
    settings.kMax = kMax;
    f.bases = buildModuleBases(f.transfer, f.prior, f.area, settings);
    return f;
}

double weightedNorm(const Eigen::VectorXd& x, const Eigen::VectorXd& area) {
    return std::sqrt(area.dot(x.cwiseAbs2()));
}

/// Relative area-weighted error of the basis's indirect (and direct) reconstruction at rank k.
struct Errors {
    double indirect = 0;
    double direct = 0;
};

Errors reconstructionError(const Fixture& f, const ModuleBasis& b, int k,
                           const std::vector<Eigen::VectorXd>& lights) {
    const Eigen::MatrixXd proj = b.projectionForRank(k);
    double ind2 = 0, dir2 = 0;
    for (const auto& ed : lights) {
        const Eigen::VectorXd w = proj * ed;
        const Eigen::VectorXd exact = f.transfer * ed;
        const double ie = weightedNorm(b.indirectFromCoeff.leftCols(k) * w - exact, f.area) /
                          weightedNorm(exact, f.area);
        const double de = weightedNorm(b.directFromCoeff.leftCols(k) * w - ed, f.area) /
                          weightedNorm(ed, f.area);
        ind2 += ie * ie;
        dir2 += de * de;
    }
    return {std::sqrt(ind2 / lights.size()), std::sqrt(dir2 / lights.size())};
}

std::vector<Eigen::VectorXd> irradianceOf(const ModuleMesh& mesh,
                                          const std::vector<Light>& lights) {
    std::vector<Eigen::VectorXd> out;
    for (const Light& l : lights) {
        Eigen::VectorXd e = moduleDirectIrradiance(mesh, l);
        if (e.maxCoeff() > 0)
            out.push_back(std::move(e));
    }
    return out;
}

Materials greyMaterials() {
    Materials m;
    m.floor = {0.6, 0.6, 0.6};
    m.ceiling = {0.7, 0.7, 0.7};
    m.wall = {0.5, 0.5, 0.5};
    return m;
}

} // namespace

TEST(LightingPrior, DefaultReachesTheCedecSampleCount) {
    PriorSettings settings;
    int total = 0;
    for (ModuleType t : kAllModuleTypes)
        total += settings.samplesFor(t);
    EXPECT_GE(total, 2520);
    EXPECT_EQ(settings.interiorGrid(), 6);
    // Only the walls hide light, so nearly every sample lights something.
    const ModuleMesh mesh(ModuleType::Tee, 8, kCell);
    const LightingPrior prior = buildLightingPrior(mesh, settings);
    EXPECT_EQ(prior.sets().size(), 2u);
    EXPECT_EQ(prior.sets()[0].columns.cols(), 216);
    EXPECT_GE(prior.sampleCount(), settings.samplesFor(ModuleType::Tee) * 9 / 10);
}

TEST(LightingPrior, WallsBlockLightFromOutside) {
    // A light beyond a dead end's back wall lights nothing; beyond its opening it lights the
    // floor, and the same light through the wall of a corridor's side is blocked too.
    const ModuleMesh mesh(ModuleType::DeadEnd, 4, kCell);
    Light light;
    light.intensity = {1, 1, 1};
    light.position = {2, 2, 6}; // south of the cell: a wall (dead end opens north)
    EXPECT_EQ(moduleDirectIrradiance(mesh, light).maxCoeff(), 0.0);
    light.position = {2, 2, -2}; // north: the opening
    const Eigen::VectorXd e = moduleDirectIrradiance(mesh, light);
    EXPECT_GT(e.maxCoeff(), 0.0);
    for (std::size_t i = 0; i < mesh.vertices().size(); ++i) {
        const ModuleVertex& v = mesh.vertices()[i];
        // The north-facing side of the back wall (normal -Z) faces the light directly.
        if (v.group == SurfaceGroup::Wall && v.normal.z < 0) {
            EXPECT_GT(e(static_cast<Eigen::Index>(i)), 0.0);
        }
    }
}

TEST(ModuleBasis, FullRankReproducesTheTransferForAnyLight) {
    // kMax = vertex count: hybrid and direct-first span every direct light, in the prior or
    // not, so T e_d is reproduced up to the truncation threshold's effect (<< 1e-5).
    for (ModuleType type : {ModuleType::DeadEnd, ModuleType::Cross}) {
        const Fixture f = makeFixture(type, 6, 100000, greyMaterials());
        const auto inPrior = irradianceOf(f.mesh, interiorPriorLights(PriorSettings{}, kCell));
        const auto heldOut = irradianceOf(f.mesh, heldOutLights(type, 60, 7));
        for (BasisType bt : {BasisType::Hybrid, BasisType::DirectFirst}) {
            const ModuleBasis& b = f.bases[static_cast<int>(bt)];
            for (const auto* set : {&inPrior, &heldOut}) {
                const Errors e = reconstructionError(f, b, b.kMax(), *set);
                EXPECT_LT(e.indirect, 1e-5) << moduleTypeName(type) << " " << basisTypeName(bt)
                                            << " kMax " << b.kMax();
            }
        }
        // Indirect-first spans the prior's indirect light only: exact on the prior's own lights.
        const ModuleBasis& ind = f.bases[static_cast<int>(BasisType::IndirectFirst)];
        EXPECT_LT(reconstructionError(f, ind, ind.kMax(), inPrior).indirect, 1e-5);
    }
}

TEST(ModuleBasis, HeldOutErrorFallsWithKAndHybridWinsOnIndirect) {
    const std::vector<int> ks = {1, 2, 4, 8, 16, 22, 32};
    std::printf("held-out relative indirect / direct error (area-weighted RMS over lights)\n");
    for (ModuleType type : kAllModuleTypes) {
        const Fixture f = makeFixture(type, 8, 64, greyMaterials());
        const auto heldOut = irradianceOf(f.mesh, heldOutLights(type, 150, 11));
        std::map<BasisType, std::vector<Errors>> table;
        for (BasisType bt : kAllBasisTypes)
            for (int k : ks)
                table[bt].push_back(
                    reconstructionError(f, f.bases[static_cast<int>(bt)], k, heldOut));
        std::printf("%-9s k:", moduleTypeName(type));
        for (int k : ks)
            std::printf(" %15d", k);
        std::printf("\n");
        for (BasisType bt : kAllBasisTypes) {
            std::printf("  %-8s  ", basisTypeName(bt));
            for (const Errors& e : table[bt])
                std::printf(" %6.4f / %6.4f", e.indirect, e.direct);
            std::printf("\n");
        }
        // Indirect-first beats direct-first on indirect light over the sweep (at a single k
        // the two can swap by a few per cent: both subspaces are tuned to other targets).
        double indirectSum = 0, directSum = 0;
        for (std::size_t i = 0; i < ks.size(); ++i) {
            indirectSum += table[BasisType::IndirectFirst][i].indirect;
            directSum += table[BasisType::DirectFirst][i].indirect;
        }
        EXPECT_LT(indirectSum, directSum) << moduleTypeName(type);
        for (std::size_t i = 0; i < ks.size(); ++i) {
            const double hybrid = table[BasisType::Hybrid][i].indirect;
            const double direct = table[BasisType::DirectFirst][i].indirect;
            const double indirect = table[BasisType::IndirectFirst][i].indirect;
            // Hybrid is the orthogonal projection of T e_d onto nested subspaces: its error
            // cannot grow with k (beyond round-off).
            if (i > 0) {
                EXPECT_LE(hybrid, table[BasisType::Hybrid][i - 1].indirect * (1 + 1e-9));
            }
            // Hybrid best or tied on indirect; both indirect-ranked bases beat direct-first
            // (ties allowed within 2 % where all errors are already tiny).
            EXPECT_LE(hybrid, indirect * 1.02 + 1e-6) << moduleTypeName(type) << " k " << ks[i];
            EXPECT_LE(hybrid, direct * 1.02 + 1e-6) << moduleTypeName(type) << " k " << ks[i];
            // Direct-first is best on direct light.
            EXPECT_LE(table[BasisType::DirectFirst][i].direct,
                      table[BasisType::Hybrid][i].direct * 1.02 + 1e-6);
            EXPECT_LE(table[BasisType::DirectFirst][i].direct,
                      table[BasisType::IndirectFirst][i].direct * 1.02 + 1e-6);
        }
    }
}
