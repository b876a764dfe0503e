#pragma once

#include "mrt/geometry/LevelMesh.h"

#include <vector>

namespace mrt {

/// How far one lighting is from another (usually MRT from the reference), over all vertices
/// and the three channels, weighted by vertex area. All three are relative to the
/// area-weighted mean of the reference, so they read as fractions of the typical value.
struct LightingError {
    double relRmse = 0;  ///< sqrt(mean_a (x - r)^2) / mean_a r
    double relMax = 0;   ///< max |x - r| / mean_a r
    double meanBias = 0; ///< mean_a (x - r) / mean_a r (signed: > 0 means too bright)
    double referenceMean = 0; ///< mean_a r, W/m^2
};

/// Compare per-vertex values (e.g. indirect irradiance) of `mesh`. A zero reference mean
/// gives zero errors when both are zero and infinite ones otherwise.
LightingError compareLighting(const LevelMesh& mesh, const std::vector<Vec3>& values,
                              const std::vector<Vec3>& reference);

} // namespace mrt
