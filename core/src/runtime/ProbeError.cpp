#include "mrt/runtime/ProbeError.h"

#include "mrt/runtime/LightProbes.h"
#include "mrt/transport/RadianceGather.h"
#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <cmath>
#include <cstdint>
#include <optional>

namespace mrt {

std::vector<Vec3> scatteredCellPoints(const Level& level, int perCell) {
    std::vector<Vec3> out;
    std::uint32_t state = 12345;
    auto next = [&] {
        state = state * 1664525u + 1013904223u;
        return 0.05 + 0.9 * (state >> 8) / double(1u << 24);
    };
    const double s = level.cellSize;
    for (const Cell& c : level.cells)
        for (int i = 0; i < perCell; ++i) {
            const double x = next(), y = next(), z = next();
            out.push_back({(c.x + x) * s, y * s, (c.z + z) * s});
        }
    return out;
}

ProbeSamples gatherProbeSamples(const LevelMesh& mesh, const RayScene& scene,
                                const std::vector<Vec3>& radiosity, std::vector<Vec3> points,
                                int raysPerAxis) {
    ProbeSamples out{std::move(points), {}};
    out.reference.resize(out.points.size() * kAxisNormals.size());
    parallelFor(out.points.size(), 4, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
            for (std::size_t n = 0; n < kAxisNormals.size(); ++n)
                out.reference[i * kAxisNormals.size() + n] = gatherIrradiance(
                    mesh, scene, radiosity, out.points[i], kAxisNormals[n], raysPerAxis);
    });
    return out;
}

ProbeError compareProbes(const LightProbes& probes, const ProbeSamples& samples) {
    MRT_CHECK(samples.reference.size() == samples.points.size() * kAxisNormals.size(),
              "%zu reference values for %zu points", samples.reference.size(),
              samples.points.size());
    double sq = 0, abs = 0, bias = 0, ref = 0;
    for (std::size_t i = 0; i < samples.points.size(); ++i)
        for (std::size_t n = 0; n < kAxisNormals.size(); ++n) {
            const std::optional<Vec3> lit = probes.irradiance(samples.points[i], kAxisNormals[n]);
            MRT_CHECK(lit.has_value(), "sample point %zu (%g, %g, %g) is in no cell", i,
                      samples.points[i].x, samples.points[i].y, samples.points[i].z);
            const Vec3 e = *lit;
            const Vec3& r = samples.reference[i * kAxisNormals.size() + n];
            for (int c = 0; c < 3; ++c) {
                const double d = e[c] - r[c];
                sq += d * d;
                abs += std::abs(d);
                bias += d;
                ref += r[c];
            }
        }
    ProbeError out;
    out.samples = static_cast<int>(samples.points.size());
    const double count = 3.0 * samples.reference.size();
    if (count == 0)
        return out;
    out.referenceMean = ref / count;
    if (out.referenceMean == 0) { // as compareLighting: exact darkness, or infinitely off
        const double e = sq == 0 ? 0.0 : INFINITY;
        out.relRmse = out.relMeanAbs = e;
        out.meanBias = bias == 0 ? 0.0 : std::copysign(INFINITY, bias);
        return out;
    }
    out.relRmse = std::sqrt(sq / count) / out.referenceMean;
    out.relMeanAbs = abs / count / out.referenceMean;
    out.meanBias = bias / count / out.referenceMean;
    return out;
}

} // namespace mrt
