#pragma once

#include "mrt/geometry/LevelMesh.h"
#include "mrt/level/Level.h"

#include <array>
#include <vector>

namespace mrt {

class LightProbes;
class RayScene;

/// The six axis directions probe lighting is checked facing: +-X, +-Y, +-Z.
inline constexpr std::array<Vec3, 6> kAxisNormals = {
    Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}, Vec3{0, 0, 1}, Vec3{0, 0, -1}};

/// Points where probe lighting is checked, with the reference irradiance there.
struct ProbeSamples {
    std::vector<Vec3> points;
    std::vector<Vec3> reference; ///< [point * 6 + normal], W/m^2 RGB, facing kAxisNormals
};

/// `perCell` points per cell of `level`, deterministic (a fixed LCG), anywhere in the middle
/// 90 % of the cell along each axis: between the probes, not on their lattice.
std::vector<Vec3> scatteredCellPoints(const Level& level, int perCell);

/// The reference at `points`: irradiance facing each axis direction, gathered with
/// raysPerAxis^2 rays from `radiosity` per vertex of `mesh` (gatherIrradiance, e.g. albedo *
/// (direct + indirect) of the reference solve). Runs on the worker threads.
ProbeSamples gatherProbeSamples(const LevelMesh& mesh, const RayScene& scene,
                                const std::vector<Vec3>& radiosity, std::vector<Vec3> points,
                                int raysPerAxis);

/// How far the probes' irradiance is from the samples' reference, over every point, normal
/// and channel, each relative to the mean reference value (as LightingError: a zero mean
/// gives zero errors when the probes are dark too, infinite ones otherwise).
struct ProbeError {
    double relRmse = 0, relMeanAbs = 0, meanBias = 0;
    double referenceMean = 0; ///< W/m^2
    int samples = 0;          ///< points (each facing six ways)
};
ProbeError compareProbes(const LightProbes& probes, const ProbeSamples& samples);

} // namespace mrt
