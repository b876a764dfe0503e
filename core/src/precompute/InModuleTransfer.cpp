#include "mrt/precompute/InModuleTransfer.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/transport/TransferMatrix.h"
#include "mrt/util/Check.h"

#include <Eigen/LU>

namespace mrt {

InModuleTransfer computeInModuleTransfer(const ModuleMesh& mesh, const Materials& materials,
                                         int bounces) {
    MRT_CHECK(bounces >= 0, "%d bounces", bounces);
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
        const Eigen::MatrixXd frho = f * rho.asDiagonal();
        if (bounces > 0) {
            // T_N = P + P^2 + ... + P^N with P = F rho (irradiance from one reflection of the
            // irradiance before), in Horner's form: T_1 = P, T_(b+1) = P (I + T_b).
            Eigen::MatrixXd t = frho;
            for (int b = 1; b < bounces; ++b) {
                t.diagonal().array() += 1.0;
                t = (frho * t).eval();
            }
            out.transfer[c] = std::move(t);
            continue;
        }
        // T = F (I - rho F)^-1 rho. By the push-through identity F (I - rho F)^-1 equals
        // (I - F rho)^-1 F: one LU solve with F as right-hand side, then scale columns by rho.
        const Eigen::MatrixXd lhs = Eigen::MatrixXd::Identity(n, n) - frho;
        const Eigen::MatrixXd x = lhs.partialPivLu().solve(f);
        out.transfer[c] = x * rho.asDiagonal();
    }
    return out;
}

} // namespace mrt
