#include "mrt/runtime/SphericalHarmonics.h"

#include <Eigen/Dense>

#include <cmath>

namespace mrt {

std::array<double, kShCount> shBasis(const Vec3& d) {
    const double x = d.x, y = d.y, z = d.z;
    return {0.282094791773878,
            0.488602511902920 * y,
            0.488602511902920 * z,
            0.488602511902920 * x,
            1.092548430592079 * x * y,
            1.092548430592079 * y * z,
            0.315391565252520 * (3 * z * z - 1),
            1.092548430592079 * x * z,
            0.546274215296040 * (x * x - y * y)};
}

void addRadiance(Sh9& sh, const Vec3& d, double radiance, double solidAngle) {
    const auto y = shBasis(d);
    for (int i = 0; i < kShCount; ++i)
        sh[i] += shCosineLobe(shBand(i)) * y[i] * radiance * solidAngle;
}

void addRadiance(Sh9Rgb& sh, const Vec3& d, const Vec3& radiance, double solidAngle) {
    const auto y = shBasis(d);
    for (int i = 0; i < kShCount; ++i)
        sh[i] += radiance * (shCosineLobe(shBand(i)) * y[i] * solidAngle);
}

double shIrradiance(const Sh9& sh, const Vec3& n) {
    const auto y = shBasis(n);
    double e = 0;
    for (int i = 0; i < kShCount; ++i)
        e += sh[i] * y[i];
    return e;
}

Vec3 shIrradiance(const Sh9Rgb& sh, const Vec3& n) {
    const auto y = shBasis(n);
    Vec3 e;
    for (int i = 0; i < kShCount; ++i)
        e += sh[i] * y[i];
    return e;
}

Eigen::Matrix<double, kShCount, kShCount> shRotation(const Eigen::Matrix3d& worldFromLocal) {
    // Fit on directions where the basis is well conditioned: the rotated function lies in
    // the same bands, so the least-squares solution is exact.
    constexpr int kDirections = 26;
    Eigen::Matrix<double, kDirections, kShCount> world, local;
    int row = 0;
    for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
                if (dx == 0 && dy == 0 && dz == 0)
                    continue;
                // Tilt off the lattice a little so no band is degenerate on the samples.
                const Eigen::Vector3d w =
                    Eigen::Vector3d(dx + 0.13 * dy, dy + 0.07 * dz, dz + 0.11 * dx).normalized();
                const Eigen::Vector3d l = worldFromLocal.transpose() * w;
                const auto yw = shBasis({w.x(), w.y(), w.z()});
                const auto yl = shBasis({l.x(), l.y(), l.z()});
                for (int i = 0; i < kShCount; ++i) {
                    world(row, i) = yw[i];
                    local(row, i) = yl[i];
                }
                ++row;
            }
    // sum_i g_i Y_i(w) = sum_j f_j Y_j(R^T w) at every sample: world * G = local.
    return world.colPivHouseholderQr().solve(local);
}

} // namespace mrt
