#pragma once

#include "mrt/util/Vec3.h"

namespace mrt {

/// The two in-plane axes of a plane with normal along `axis`, in increasing order.
constexpr int tangentAxis(int axis, int which) {
    return which == 0 ? (axis == 0 ? 1 : 0) : (axis == 2 ? 1 : 2);
}

/// An axis-aligned rectangle in the plane p[axis] = plane, facing along sign * e_axis.
/// All module surfaces are such rectangles (rotations are multiples of 90 degrees), which
/// is what lets form factors between them be evaluated in closed form.
struct AxisRect {
    int axis = 1;      ///< 0 = x, 1 = y, 2 = z: the normal's axis
    int sign = 1;      ///< +1 or -1: the normal's direction along that axis
    double plane = 0;  ///< coordinate of the plane along `axis`, metres
    double lo[2] = {}; ///< minimum along tangentAxis(axis, 0) and tangentAxis(axis, 1)
    double hi[2] = {}; ///< maximum along the same axes

    double area() const { return (hi[0] - lo[0]) * (hi[1] - lo[1]); }
    Vec3 normal() const {
        Vec3 n;
        n[axis] = sign;
        return n;
    }
    /// A point of the plane from its two tangent coordinates.
    Vec3 point(double t0, double t1) const {
        Vec3 p;
        p[axis] = plane;
        p[tangentAxis(axis, 0)] = t0;
        p[tangentAxis(axis, 1)] = t1;
        return p;
    }
    Vec3 center() const { return point(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])); }
};

} // namespace mrt
