#pragma once

#include "mrt/util/Vec3.h"

#include <vector>

namespace mrt {

class LevelMesh;
class RayScene;

/// Irradiance (W/m^2 RGB) at world point `point` of a surface facing `normal` (any length),
/// from the radiance radiosity / pi of the level's surfaces around it: `radiosity` per mesh
/// vertex (W/m^2 RGB, e.g. albedo * (direct + indirect) of the reference solve), interpolated
/// across the triangle each ray hits, as the renderer shows it. samplesPerAxis^2 stratified
/// cosine-weighted rays (concentric map, cell centres: deterministic). A ray that hits the
/// back of a surface or leaves the level sees black; light sources are not included. The
/// reference for the light probes. Thread-safe.
Vec3 gatherIrradiance(const LevelMesh& mesh, const RayScene& scene,
                      const std::vector<Vec3>& radiosity, const Vec3& point, const Vec3& normal,
                      int samplesPerAxis = 64);

} // namespace mrt
