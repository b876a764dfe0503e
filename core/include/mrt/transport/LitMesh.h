#pragma once

#include "mrt/util/Result.h"
#include "mrt/util/Vec3.h"

#include <string>
#include <vector>

namespace mrt {

class LevelMesh;

/// Total power on the level's surfaces, watts: sum over vertices of irradiance x area,
/// mean over RGB.
struct LightingPower {
    double direct = 0;
    double indirect = 0;
};

LightingPower lightingPower(const LevelMesh& mesh, const std::vector<Vec3>& direct,
                            const std::vector<Vec3>& indirect);

/// Write the lit mesh as binary little-endian PLY (written atomically): one vertex per mesh
/// vertex with float properties x y z nx ny nz area albedo_r albedo_g albedo_b direct_r
/// direct_g direct_b indirect_r indirect_g indirect_b (irradiance in W/m^2), and the
/// triangles as `vertex_indices`.
Status writeLitPly(const std::string& path, const LevelMesh& mesh, const std::vector<Vec3>& direct,
                   const std::vector<Vec3>& indirect);

} // namespace mrt
