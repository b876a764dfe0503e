#pragma once

#include "mrt/geometry/AxisRect.h"

namespace mrt {

/// A_a F_ab in m^2: the area-weighted form factor between two axis-aligned rectangles,
/// unoccluded, in closed form (parallel and perpendicular rectangle formulas). Symmetric:
/// areaFormFactor(a, b) == areaFormFactor(b, a) up to round-off, which is reciprocity
/// A_a F_ab = A_b F_ba. Zero when the rectangles do not face each other.
double areaFormFactor(const AxisRect& a, const AxisRect& b);

/// The same quantity by 2x2 Gauss-Legendre points on each rectangle (16 kernel evaluations).
/// Fourth-order accurate in (size / distance): used for pairs more than a cell apart.
double areaFormFactorGauss(const AxisRect& a, const AxisRect& b);

/// The same quantity by an n x n midpoint rule on each rectangle (n^4 evaluations): a slow,
/// independent check of the closed forms for tests.
double areaFormFactorMidpoint(const AxisRect& a, const AxisRect& b, int n);

} // namespace mrt
