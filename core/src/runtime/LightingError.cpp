#include "mrt/runtime/LightingError.h"

#include "mrt/util/Check.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mrt {

LightingError compareLighting(const LevelMesh& mesh, const std::vector<Vec3>& values,
                              const std::vector<Vec3>& reference) {
    const auto& verts = mesh.vertices();
    MRT_CHECK(values.size() == verts.size() && reference.size() == verts.size(),
              "%zu values, %zu reference values, %zu vertices", values.size(),
              reference.size(), verts.size());
    double area = 0, sum = 0, diff = 0, diff2 = 0, maxDiff = 0;
    for (std::size_t i = 0; i < verts.size(); ++i) {
        const double a = verts[i].area;
        for (int c = 0; c < 3; ++c) {
            const double d = values[i][c] - reference[i][c];
            area += a;
            sum += a * reference[i][c];
            diff += a * d;
            diff2 += a * d * d;
            maxDiff = std::max(maxDiff, std::abs(d));
        }
    }
    LightingError e;
    if (area <= 0)
        return e;
    e.referenceMean = sum / area;
    if (e.referenceMean <= 0) {
        const double inf = std::numeric_limits<double>::infinity();
        if (maxDiff > 0)
            e.relRmse = e.relMax = inf;
        return e;
    }
    e.relRmse = std::sqrt(diff2 / area) / e.referenceMean;
    e.relMax = maxDiff / e.referenceMean;
    e.meanBias = diff / area / e.referenceMean;
    return e;
}

} // namespace mrt
