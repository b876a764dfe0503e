// SH9 irradiance (SphericalHarmonics.h): projection and cosine convolution are exact for
// radiance of bands 0..2, and rotation only moves coefficients within a band.
#include "mrt/runtime/SphericalHarmonics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <numbers>

using namespace mrt;

namespace {

constexpr double kPi = std::numbers::pi;

/// Irradiance SH of radiance L(w) by a product quadrature (8-point Gauss-Legendre in
/// cos(theta) x 16 uniform azimuths): exact for polynomials in w of degree <= 15, so the
/// projection of any polynomial radiance of degree <= 2 times an SH9 basis function is exact.
Sh9 project(const std::function<double(const Vec3&)>& radiance) {
    static const double nodes[8] = {-0.9602898564975363, -0.7966664774136267,
                                    -0.5255324099163290, -0.1834346424956498,
                                    0.1834346424956498,  0.5255324099163290,
                                    0.7966664774136267,  0.9602898564975363};
    static const double weights[8] = {0.1012285362903763, 0.2223810344533745,
                                      0.3137066458778873, 0.3626837833783620,
                                      0.3626837833783620, 0.3137066458778873,
                                      0.2223810344533745, 0.1012285362903763};
    constexpr int kAzimuths = 16;
    Sh9 sh{};
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < kAzimuths; ++j) {
            const double z = nodes[i], r = std::sqrt(1 - z * z);
            const double phi = 2 * kPi * (j + 0.5) / kAzimuths;
            const Vec3 w{r * std::cos(phi), r * std::sin(phi), z};
            addRadiance(sh, w, radiance(w), weights[i] * 2 * kPi / kAzimuths);
        }
    return sh;
}

std::vector<Vec3> testNormals() {
    std::vector<Vec3> n = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int i = 0; i < 20; ++i) {
        const double a = 0.7 * i + 0.3, b = 1.3 * i + 0.1;
        n.push_back(normalize(Vec3{std::sin(a) * std::cos(b), std::sin(a) * std::sin(b),
                                   std::cos(a)}));
    }
    return n;
}

} // namespace

TEST(ProbeSh, BasisIsOrthonormal) {
    // <Y_i, Y_j> over the sphere by the same exact quadrature.
    for (int j = 0; j < kShCount; ++j) {
        const Sh9 sh = project([j](const Vec3& w) { return shBasis(w)[j]; });
        for (int i = 0; i < kShCount; ++i)
            EXPECT_NEAR(sh[i] / shCosineLobe(shBand(i)), i == j ? 1.0 : 0.0, 1e-12)
                << i << " " << j;
    }
}

TEST(ProbeSh, ConstantRadianceGivesPiTimesRadiance) {
    // E(n) = integral of L max(0, n.w) dw = pi L for every normal.
    const Sh9 sh = project([](const Vec3&) { return 2.5; });
    for (const Vec3& n : testNormals())
        EXPECT_NEAR(shIrradiance(sh, n), kPi * 2.5, 1e-12);
}

TEST(ProbeSh, LinearRadianceIsReproducedExactly) {
    // L(w) = a + b.w: E(n) = pi a + (2 pi / 3) b.n (the hemisphere integral of w max(0, n.w)
    // is 2 pi / 3 n). Negative radiance in places is fine: the identity is linear.
    const double a = 1.7;
    const Vec3 b{0.4, -1.1, 0.8};
    const Sh9 sh = project([&](const Vec3& w) { return a + dot(b, w); });
    for (const Vec3& n : testNormals())
        EXPECT_NEAR(shIrradiance(sh, n), kPi * a + 2 * kPi / 3 * dot(b, n), 1e-12);
}

TEST(ProbeSh, QuadraticRadianceIsReproducedExactly) {
    // L(w) = w_x^2 = 1/3 + (w_x^2 - 1/3): E(n) = pi / 3 + (pi / 4) (n_x^2 - 1/3); e.g.
    // facing +x pi / 2 (the hemisphere integral of cos^3), facing +y pi / 4.
    const Sh9 sh = project([](const Vec3& w) { return w.x * w.x; });
    EXPECT_NEAR(shIrradiance(sh, {1, 0, 0}), kPi / 2, 1e-12);
    EXPECT_NEAR(shIrradiance(sh, {0, 1, 0}), kPi / 4, 1e-12);
    for (const Vec3& n : testNormals())
        EXPECT_NEAR(shIrradiance(sh, n), kPi / 3 + kPi / 4 * (n.x * n.x - 1.0 / 3), 1e-12);
}

TEST(ProbeSh, RgbMatchesPerChannel) {
    Sh9Rgb rgb{};
    Sh9 r{}, g{};
    const Vec3 d = normalize(Vec3{0.3, 0.5, -0.8});
    addRadiance(rgb, d, {1, 2, 0}, 0.1);
    addRadiance(r, d, 1, 0.1);
    addRadiance(g, d, 2, 0.1);
    // The same sums in another order (the compiler may fuse multiply-adds differently): equal
    // to a few rounding errors of the terms (each at most 0.1 x 0.3), not bit for bit.
    for (const Vec3& n : testNormals()) {
        EXPECT_NEAR(shIrradiance(rgb, n).x, shIrradiance(r, n), 1e-14);
        EXPECT_NEAR(shIrradiance(rgb, n).y, shIrradiance(g, n), 1e-14);
        EXPECT_EQ(shIrradiance(rgb, n).z, 0.0);
    }
}

TEST(ProbeSh, RotationMovesTheFunction) {
    // A quadratic-and-linear radiance in a local frame; its rotated SH evaluated at R n must
    // equal the local SH at n.
    const auto radiance = [](const Vec3& w) { return 1 + 0.5 * w.x - 0.3 * w.y + w.z * w.x; };
    const Sh9 local = project(radiance);
    for (double angle : {kPi / 2, kPi, 3 * kPi / 2, 0.7}) {
        const Eigen::Matrix3d rot =
            Eigen::AngleAxisd(angle, Eigen::Vector3d(0.2, 1, -0.4).normalized())
                .toRotationMatrix();
        const Eigen::Matrix<double, kShCount, 1> world =
            shRotation(rot) * Eigen::Map<const Eigen::Matrix<double, kShCount, 1>>(local.data());
        Sh9 w;
        for (int i = 0; i < kShCount; ++i)
            w[i] = world(i);
        for (const Vec3& n : testNormals()) {
            const Eigen::Vector3d rn = rot * Eigen::Vector3d(n.x, n.y, n.z);
            EXPECT_NEAR(shIrradiance(w, {rn.x(), rn.y(), rn.z()}), shIrradiance(local, n), 1e-12);
        }
    }
}
