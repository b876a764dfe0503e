#pragma once

#include "mrt/level/Level.h"

#include <vector>

namespace mrt {

class LevelMesh;
class RayScene;

/// Smallest light-to-vertex distance used in I cos(theta) / r^2, metres. A vertex stands for
/// a patch of side h = cell / resolution; the patch-averaged irradiance of a point light can
/// never exceed pi I / h^2 (light touching the patch), which the point formula reaches at
/// r = h / sqrt(pi). Clamping there keeps a light on or near a surface finite and never
/// brighter than any placement of that light could make the patch.
double minLightDistance(double cellSize, int resolution);

/// Spot cone factor in [0, 1]: 1 inside the inner half-angle, 0 outside the outer one,
/// smoothstep between. 1 for point lights.
double spotFactor(const Light& light, const Vec3& toPoint);

/// Unshadowed irradiance (W/m^2, RGB) from one light at point p with unit normal n.
Vec3 unshadowedIrradiance(const Light& light, const Vec3& p, const Vec3& n, double minDistance);

/// Direct irradiance (W/m^2, RGB) at every mesh vertex from all lights, with hard shadows.
std::vector<Vec3> computeDirectIrradiance(const LevelMesh& mesh, const RayScene& scene,
                                          const std::vector<Light>& lights);

/// One light's direct irradiance on the cells it can reach: values[i] belongs to vertex
/// cellFirstVertex(cells[c]) + local for consecutive cells. Every other vertex gets exactly 0.
struct LightContribution {
    std::vector<int> cells;
    std::vector<Vec3> values;
    /// Where each cell's values start, and one past the last (cells.size() + 1 entries): the
    /// values stay readable after the mesh they came from was edited.
    std::vector<std::size_t> starts;
};

/// The contribution of `light` to the vertices of `cells` (the cells it can reach: see
/// cellsLitBy). Added light by light in level order onto zeros, the sum is bit-identical to
/// computeDirectIrradiance.
LightContribution computeLightContribution(const LevelMesh& mesh, const RayScene& scene,
                                           const Light& light, const std::vector<int>& cells);

/// The same after a layout edit, computing only what may have changed: cells[c] copies the
/// values of `previous`'s cell previousOf[c] when that is >= 0 (the caller vouches that the
/// cell and every ray to it are unchanged: the cell is unchanged and sees no changed
/// position); every other cell is computed. Bit-identical to computeLightContribution.
/// `computedCells` (optional) counts the cells computed.
LightContribution updateLightContribution(const LevelMesh& mesh, const RayScene& scene,
                                          const Light& light, const std::vector<int>& cells,
                                          const LightContribution& previous,
                                          const std::vector<int>& previousOf,
                                          int* computedCells = nullptr);

} // namespace mrt
