// How probes see their cell's reflected direct light (ProbeSettings::direct): Exact reads it
// at every vertex, Basis through the module's basis. The two agree when the direct light
// lies in the basis, and differ otherwise (what that costs against the reference is in
// ProbeAccuracy.SampleLevels).
#include "TestLevels.h"

#include "mrt/runtime/LightProbes.h"

#include <gtest/gtest.h>

using namespace mrt;

namespace {

constexpr int kResolution = 4;

/// Dead end, corridor, corner: three module types, so that each has its own basis.
Level threeTypes() {
    Level level = test::uniformLevel({test::cell(0, 0, ModuleType::DeadEnd, 90),
                                      test::cell(1, 0, ModuleType::Corridor, 90),
                                      test::cell(2, 0, ModuleType::Corner, 180)},
                                     0.6);
    level.cells[1].material.floor = Vec3{0.8, 0.4, 0.2}; // a coloured variant: three channels
    level.lights.push_back(test::pointLight({1.5, 2.6, 1.9}, {20, 16, 12}));
    return level;
}

/// Probe SH of `level` lit by `direct` (MRT at default settings), with `mode`.
std::vector<float> probeSh(const Level& level, const LevelMesh& mesh,
                           const std::vector<Vec3>& direct, ProbeDirect mode,
                           Precision reconstruct = Precision::Float32) {
    ModuleCache& cache = test::sharedCache(kResolution);
    MrtSettings mrt;
    mrt.reconstruct = reconstruct;
    const MrtSolver solver(level, mesh, cache, mrt);
    ProbeSettings ps;
    ps.grid = 3;
    ps.direct = mode;
    LightProbes probes(level, mesh, cache, mrt, ps);
    probes.update(solver.relight(direct), direct);
    return probes.shData();
}

/// The largest difference between the probes' SH in Basis and in Exact mode, relative to
/// the largest Exact value.
double basisAgainstExact(const Level& level, const LevelMesh& mesh,
                         const std::vector<Vec3>& direct) {
    const std::vector<float> exact = probeSh(level, mesh, direct, ProbeDirect::Exact);
    const std::vector<float> basis = probeSh(level, mesh, direct, ProbeDirect::Basis);
    double diff = 0, scale = 0;
    for (std::size_t i = 0; i < exact.size(); ++i) {
        diff = std::max(diff, std::abs(double(basis[i]) - exact[i]));
        scale = std::max(scale, std::abs(double(exact[i])));
    }
    return diff / scale;
}

} // namespace

TEST(ProbeDirect, BasisMatchesExactWhenTheDirectLightIsInTheBasis) {
    // Direct light made of basis vectors, e_d = B_d w per cell and channel (w different in
    // each): B_d+ B_d = I, so w0 = w and S rho B_d w0 = S rho e_d. Only float rounding is
    // left. (Negative values are fine: every step is linear.)
    const Level level = threeTypes();
    const LevelMesh mesh(level, kResolution);
    ModuleCache& cache = test::sharedCache(kResolution);
    const LevelVariants grouped = levelVariants(level);
    const int k = MrtSettings{}.k;
    std::vector<Vec3> direct(mesh.vertices().size());
    for (std::size_t cell = 0; cell < level.cells.size(); ++cell) {
        const auto module = cache.get(grouped.variants[grouped.ofCell[cell]]);
        for (int c = 0; c < 3; ++c) {
            const ModuleBasis& basis = module->basis(module->grey ? 0 : c, BasisType::Hybrid);
            Eigen::VectorXd w(k);
            for (int i = 0; i < k; ++i)
                w(i) = std::cos(1.3 * i + 0.7 * c + 2.1 * static_cast<double>(cell)) / (1 + i);
            const Eigen::VectorXd e = basis.directFromCoeff.leftCols(k) * w;
            const int first = mesh.cellFirstVertex(static_cast<int>(cell));
            ASSERT_EQ(e.size(), mesh.cellVertexCount(static_cast<int>(cell)));
            for (Eigen::Index v = 0; v < e.size(); ++v)
                direct[first + v][c] = e(v);
        }
    }
    const double d = basisAgainstExact(level, mesh, direct);
    std::printf("direct light in the basis: Basis against Exact, max difference %.2e of the "
                "largest SH value\n", d);
    EXPECT_LT(d, 1e-4);
}

TEST(ProbeDirect, BasisKeepsOnlyWhatTheBasisHoldsOfAPointLight) {
    // A point light's direct light is not in the basis: the probes differ, by what the
    // basis misses of its hot spot (a few percent of the brightest SH value at k 16), but
    // the projection keeps the bulk of it.
    const Level level = threeTypes();
    const LevelMesh mesh(level, kResolution);
    const RayScene scene(mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    const double d = basisAgainstExact(level, mesh, direct);
    std::printf("point light: Basis against Exact, max difference %.3f of the largest SH "
                "value\n", d);
    EXPECT_GT(d, 1e-3);
    EXPECT_LT(d, 0.3);
}

TEST(ProbeDirect, Bf16StateStaysWithinItsRoundingOfTheFloatProbes) {
    // With the reconstruction in bfloat16 the probes read the cells' state in bfloat16 too
    // (operator and state rounded, sums in float), both ways of seeing the direct light.
    // The relight's state itself is the float one, so the probes move by that rounding
    // alone: measured 1.6e-3 (exact) and 2.5e-3 (basis) of the largest SH value at most,
    // where the probes' own error against the reference is 3-17 %. Bound: 2.5 units of
    // bfloat16 rounding (2^-8 each), 1e-2, as for the vertices
    // (MrtPropagation.Bf16ReconstructionStaysWithinItsRoundingOfTheFloatAnswer).
    const Level level = threeTypes();
    const LevelMesh mesh(level, kResolution);
    const RayScene scene(mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    for (ProbeDirect mode : {ProbeDirect::Exact, ProbeDirect::Basis}) {
        const std::vector<float> fp32 = probeSh(level, mesh, direct, mode);
        const std::vector<float> bf16 = probeSh(level, mesh, direct, mode, Precision::BFloat16);
        ASSERT_EQ(bf16.size(), fp32.size());
        double diff = 0, scale = 0;
        for (std::size_t i = 0; i < fp32.size(); ++i) {
            diff = std::max(diff, std::abs(double(bf16[i]) - fp32[i]));
            scale = std::max(scale, std::abs(double(fp32[i])));
        }
        std::printf("%s: bf16 state against fp32, max difference %.2e of the largest SH value\n",
                    mode == ProbeDirect::Exact ? "exact" : "basis", diff / scale);
        EXPECT_GT(diff, 0) << "it does round";
        EXPECT_LT(diff / scale, 1e-2);
    }
}
