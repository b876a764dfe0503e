#include "mrt/precompute/InModuleTransfer.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/transport/TransferMatrix.h"

#include <Eigen/LU>

namespace mrt {

InModuleTransfer computeInModuleTransfer(const ModuleMesh& mesh, const Materials& materials) {
    // The module alone, unrotated at the origin: exactly the patches of its local frame.
    Level single;
    single.cellSize = mesh.cellSize();
    single.materials = materials;
    Cell cell;
    cell.module = mesh.type();
    single.cells.push_back(cell);
    const LevelMesh levelMesh(single, mesh.resolution());
    const TransferMatrix g(levelMesh);

    const int n = static_cast<int>(mesh.vertices().size());
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
        for (auto k = g.rowStart()[i]; k < g.rowStart()[i + 1]; ++k)
            f(i, g.columns()[k]) = g.values()[k] / g.areas()[i];

    InModuleTransfer out;
    out.grey = true;
    for (SurfaceGroup group : {SurfaceGroup::Floor, SurfaceGroup::Ceiling, SurfaceGroup::Wall}) {
        const Vec3& a = materials[group];
        out.grey = out.grey && a.x == a.y && a.y == a.z;
    }
    for (int c = 0; c < (out.grey ? 1 : 3); ++c) {
        Eigen::VectorXd rho(n);
        for (int i = 0; i < n; ++i)
            rho(i) = materials[mesh.vertices()[i].group][c];
        // T = F (I - rho F)^-1 rho. By the push-through identity F (I - rho F)^-1 equals
        // (I - F rho)^-1 F: one LU solve with F as right-hand side, then scale columns by rho.
        const Eigen::MatrixXd lhs = Eigen::MatrixXd::Identity(n, n) - f * rho.asDiagonal();
        const Eigen::MatrixXd x = lhs.partialPivLu().solve(f);
        out.transfer[c] = x * rho.asDiagonal();
    }
    return out;
}

} // namespace mrt
