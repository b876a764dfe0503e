#pragma once

#include "mrt/geometry/ModuleMesh.h"
#include "mrt/level/Level.h"

#include <Eigen/Core>

#include <array>

namespace mrt {

/// All-bounce transfer inside one module, in its local frame, per colour channel:
/// e_ind = T e_d with T = F (I - rho F)^-1 rho, from the same form factors the reference solver
/// uses (a cell is convex, so nothing is occluded). Light leaving through open sides is lost.
struct InModuleTransfer {
    std::array<Eigen::MatrixXd, 3> transfer; ///< T per channel, vertices x vertices
    bool grey = false; ///< all albedos grey: the three matrices are equal (only [0] is filled)
};

/// Compute T for a module type with the given albedos (the module's own, overrides applied).
/// bounces 0: every bounce, by direct inversion (the default). bounces N > 0: only the first N,
/// T_N = sum over b = 1..N of (F rho)^b, the truncated series an iterative precompute stops at
/// (CEDEC's ran 20 bounces); it costs N - 1 products of n x n matrices and loses the light of
/// the bounces after N (README, "What accuracy costs": the bench sweeps it).
InModuleTransfer computeInModuleTransfer(const ModuleMesh& mesh, const Materials& materials,
                                         int bounces = 0);

} // namespace mrt
