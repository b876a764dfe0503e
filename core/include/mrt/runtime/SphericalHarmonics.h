#pragma once

#include "mrt/util/Vec3.h"

#include <Eigen/Core>

#include <array>
#include <numbers>

namespace mrt {

// Real spherical harmonics up to band 2 (SH9) and the irradiance convention of the light
// probes (Ramamoorthi & Hanrahan 2001, "An efficient representation for irradiance
// environment maps").
//
// Basis: the usual real SH in the order (l, m) = (0,0) (1,-1) (1,0) (1,1) (2,-2) (2,-1)
// (2,0) (2,1) (2,2), i.e. Y = 0.282095; 0.488603 (y, z, x); 1.092548 xy, 1.092548 yz,
// 0.315392 (3z^2 - 1), 1.092548 xz, 0.546274 (x^2 - y^2), of a unit direction in world (or
// module) axes. Only whole bands are used, so which axis is "polar" does not matter.
//
// Probes store *irradiance* SH: E_lm = A_l L_lm, where L_lm = integral of L(w) Y_lm(w) dw is
// the projection of the incident radiance (W/m^2/sr, w pointing away from the probe towards
// what it sees) and A_l are the cosine-lobe convolution constants A_0 = pi, A_1 = 2 pi / 3,
// A_2 = pi / 4. The irradiance of a surface at the probe facing n is then
// E(n) = sum_lm E_lm Y_lm(n) (W/m^2): exact for radiance of bands 0..2 (constant, linear and
// quadratic in w), and within a few percent for smooth lighting otherwise.

/// Number of SH coefficients up to band 2.
inline constexpr int kShCount = 9;

/// Band l of coefficient i: 0, 1, 1, 1, 2, 2, 2, 2, 2.
constexpr int shBand(int i) { return i == 0 ? 0 : (i < 4 ? 1 : 2); }

/// Cosine-lobe convolution constant A_l of band l: pi, 2 pi / 3, pi / 4.
constexpr double shCosineLobe(int band) {
    return band == 0 ? std::numbers::pi
                     : (band == 1 ? 2 * std::numbers::pi / 3 : std::numbers::pi / 4);
}

/// The nine basis functions at unit direction d.
std::array<double, kShCount> shBasis(const Vec3& d);

/// Irradiance SH of one colour channel or of RGB (one Vec3 per coefficient).
using Sh9 = std::array<double, kShCount>;
using Sh9Rgb = std::array<Vec3, kShCount>;

/// Add radiance `radiance` (W/m^2/sr) arriving from direction d (unit, from the probe
/// towards the source) over solid angle `solidAngle` (sr) to irradiance SH `sh`.
void addRadiance(Sh9& sh, const Vec3& d, double radiance, double solidAngle);
void addRadiance(Sh9Rgb& sh, const Vec3& d, const Vec3& radiance, double solidAngle);

/// Irradiance (W/m^2) facing unit normal n from irradiance SH (not clamped: SH9 of strongly
/// directional light can ring slightly below zero facing away from it).
double shIrradiance(const Sh9& sh, const Vec3& n);
Vec3 shIrradiance(const Sh9Rgb& sh, const Vec3& n);

/// The 9x9 matrix taking SH coefficients of a function in a local frame to those of the same
/// function in the world frame, where worldFromLocal is a rotation (orthonormal, det +1):
/// g(w) = f(worldFromLocal^T w). Exact up to round-off (each band rotates within itself).
Eigen::Matrix<double, kShCount, kShCount> shRotation(const Eigen::Matrix3d& worldFromLocal);

} // namespace mrt
