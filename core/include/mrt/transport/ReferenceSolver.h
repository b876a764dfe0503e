#pragma once

#include "mrt/util/Vec3.h"

#include <array>
#include <vector>

namespace mrt {

class TransferMatrix;

/// Settings of the reference solve.
struct ReferenceSettings {
    double tolerance = 1e-4;  ///< bound on the relative error of the radiosity (see below)
    int maxIterations = 10000;
};

/// Convergence of one colour channel.
struct ChannelConvergence {
    int iterations = 0;
    double relativeResidual = 0; ///< final preconditioned residual over right-hand side
    bool converged = true;
};

/// Per-vertex indirect irradiance (W/m^2, RGB) of the global solve and how it converged.
struct ReferenceSolution {
    std::vector<Vec3> indirect;
    std::array<ChannelConvergence, 3> channels;
};

/// Global multi-bounce diffuse interreflection, all vertices at once, no modular approximation.
/// Radiosity b = rho (e_d + F b) with F = A^-1 G is rewritten as the symmetric positive
/// definite system (A / rho - G) b = A e_d and solved per channel by conjugate gradients with
/// a Jacobi preconditioner. The preconditioned matrix has eigenvalues in [1 - rho_max,
/// 1 + rho_max], so stopping at a preconditioned residual of tolerance * (1 - rho_max) /
/// (1 + rho_max) bounds the relative error of b (in the A / rho norm) by the tolerance.
/// Vertices with zero albedo in a channel reflect nothing and leave that channel's system.
/// Deterministic: no sampling, fixed summation order.
ReferenceSolution solveReference(const TransferMatrix& transfer, const std::vector<Vec3>& albedo,
                                 const std::vector<Vec3>& direct,
                                 const ReferenceSettings& settings = {});

} // namespace mrt
