#include "mrt/transport/FormFactor.h"

#include "mrt/util/Check.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace mrt {

namespace {

constexpr double kPi = std::numbers::pi;

/// Antiderivative for parallel rectangles a distance d apart: d^4 P / dt^2 ds^2 equals the
/// kernel d^2 / (pi (t^2 + s^2 + d^2)^2), t and s the offsets along the two shared axes.
double parallelPotential(double t, double s, double d) {
    const double a = std::sqrt(s * s + d * d);
    const double b = std::sqrt(t * t + d * d);
    return (t * a * std::atan(t / a) + s * b * std::atan(s / b) -
            0.5 * d * d * std::log(t * t + s * s + d * d)) /
           (2.0 * kPi);
}

/// Antiderivative for perpendicular rectangles: d^4 K / dt^2 du dw equals the kernel
/// u w / (pi (t^2 + u^2 + w^2)^2), t along the shared axis, u and w the distances from each
/// other's plane. The limits at c = 0 and R = 0 are zero.
double perpendicularPotential(double t, double u, double w) {
    const double c2 = u * u + w * w;
    const double r2 = t * t + c2;
    double v = 0.0;
    if (r2 > 0)
        v += 0.5 * (t * t - c2) * std::log(r2);
    if (c2 > 0) {
        const double c = std::sqrt(c2);
        v += 2.0 * c * t * std::atan(t / c);
    }
    return -v / (4.0 * kPi);
}

/// Range of a rectangle along world axis `axis` (its plane coordinate if it is the normal).
void extent(const AxisRect& r, int axis, double& lo, double& hi) {
    if (axis == r.axis) {
        lo = hi = r.plane;
        return;
    }
    const int k = tangentAxis(r.axis, 0) == axis ? 0 : 1;
    lo = r.lo[k];
    hi = r.hi[k];
}

/// Signed distances of [lo, hi] from a plane along its normal, sorted; false when the range
/// lies behind the plane (no light exchanged). Ranges never straddle a plane: every surface
/// lies inside one grid cell and every plane is a grid plane.
bool frontRange(double lo, double hi, double plane, int sign, double& near, double& far) {
    double a = sign * (lo - plane), b = sign * (hi - plane);
    if (a > b)
        std::swap(a, b);
    const double tol = 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)});
    if (b <= tol)
        return false;
    MRT_CHECK(a >= -tol, "rectangle straddles a plane: [%g, %g] vs %g", lo, hi, plane);
    near = std::max(0.0, a);
    far = b;
    return true;
}

} // namespace

double areaFormFactor(const AxisRect& a, const AxisRect& b) {
    if (a.axis == b.axis) {
        const double d = b.plane - a.plane;
        if (a.sign * d <= 0 || b.sign * d >= 0)
            return 0.0; // coplanar or facing away
        const double dist = std::abs(d);
        const double x[2] = {a.lo[0], a.hi[0]}, y[2] = {a.lo[1], a.hi[1]};
        const double xi[2] = {b.lo[0], b.hi[0]}, eta[2] = {b.lo[1], b.hi[1]};
        double sum = 0.0;
        for (int i = 0; i < 2; ++i)
            for (int k = 0; k < 2; ++k)
                for (int j = 0; j < 2; ++j)
                    for (int l = 0; l < 2; ++l) {
                        const double sgn = ((i + k + j + l) & 1) ? -1.0 : 1.0;
                        sum += sgn * parallelPotential(x[i] - xi[k], y[j] - eta[l], dist);
                    }
        return std::max(0.0, sum);
    }

    // Perpendicular: C is the axis both planes contain.
    const int axisC = 3 - a.axis - b.axis;
    double uNear, uFar, wNear, wFar, lo, hi;
    extent(b, a.axis, lo, hi);
    if (!frontRange(lo, hi, a.plane, a.sign, uNear, uFar))
        return 0.0;
    extent(a, b.axis, lo, hi);
    if (!frontRange(lo, hi, b.plane, b.sign, wNear, wFar))
        return 0.0;
    double x[2], xi[2];
    extent(a, axisC, x[0], x[1]);
    extent(b, axisC, xi[0], xi[1]);
    const double u[2] = {uNear, uFar}, w[2] = {wNear, wFar};
    double sum = 0.0;
    for (int i = 0; i < 2; ++i)
        for (int k = 0; k < 2; ++k)
            for (int j = 0; j < 2; ++j)
                for (int l = 0; l < 2; ++l) {
                    const double sgn = ((i + k + j + l + 1) & 1) ? -1.0 : 1.0;
                    sum += sgn * perpendicularPotential(x[i] - xi[k], u[j], w[l]);
                }
    return std::max(0.0, sum);
}

namespace {

/// Point-to-point kernel cos_a cos_b / (pi r^2), zero when either side faces away.
double pointKernel(const Vec3& p, const Vec3& np, const Vec3& q, const Vec3& nq) {
    const Vec3 r = q - p;
    const double r2 = dot(r, r);
    if (r2 <= 0)
        return 0.0;
    const double ca = dot(np, r), cb = -dot(nq, r);
    if (ca <= 0 || cb <= 0)
        return 0.0;
    return ca * cb / (kPi * r2 * r2);
}

double integrate(const AxisRect& a, const AxisRect& b, int n, const double* nodes,
                 const double* weights) {
    const Vec3 na = a.normal(), nb = b.normal();
    double sum = 0.0;
    for (int i0 = 0; i0 < n; ++i0)
        for (int i1 = 0; i1 < n; ++i1) {
            const Vec3 p = a.point(a.lo[0] + nodes[i0] * (a.hi[0] - a.lo[0]),
                                   a.lo[1] + nodes[i1] * (a.hi[1] - a.lo[1]));
            for (int j0 = 0; j0 < n; ++j0)
                for (int j1 = 0; j1 < n; ++j1) {
                    const Vec3 q = b.point(b.lo[0] + nodes[j0] * (b.hi[0] - b.lo[0]),
                                           b.lo[1] + nodes[j1] * (b.hi[1] - b.lo[1]));
                    sum += weights[i0] * weights[i1] * weights[j0] * weights[j1] *
                           pointKernel(p, na, q, nb);
                }
        }
    return sum * a.area() * b.area();
}

} // namespace

double areaFormFactorGauss(const AxisRect& a, const AxisRect& b) {
    const double g = 0.5 / std::sqrt(3.0);
    const double nodes[2] = {0.5 - g, 0.5 + g};
    const double weights[2] = {0.5, 0.5};
    return integrate(a, b, 2, nodes, weights);
}

double areaFormFactorMidpoint(const AxisRect& a, const AxisRect& b, int n) {
    std::vector<double> nodes(n), weights(n, 1.0 / n);
    for (int i = 0; i < n; ++i)
        nodes[i] = (i + 0.5) / n;
    return integrate(a, b, n, nodes.data(), weights.data());
}

} // namespace mrt
