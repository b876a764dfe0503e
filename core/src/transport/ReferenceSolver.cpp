#include "mrt/transport/ReferenceSolver.h"

#include "mrt/transport/TransferMatrix.h"
#include "mrt/util/Check.h"

#include <algorithm>
#include <cmath>

namespace mrt {

namespace {

double dotProduct(const std::vector<double>& a, const std::vector<double>& b) {
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        sum += a[i] * b[i];
    return sum;
}

/// Solve (A / rho - G) b = A e_d for one channel; returns b.
std::vector<double> solveChannel(const TransferMatrix& transfer, const std::vector<double>& rho,
                                 const std::vector<double>& direct,
                                 const ReferenceSettings& settings, ChannelConvergence& report) {
    const std::size_t n = transfer.size();
    const auto& area = transfer.areas();
    std::vector<double> b(n, 0.0), diag(n, 0.0), rhs(n, 0.0);
    double rhoMax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (rho[i] > 0) {
            diag[i] = area[i] / rho[i];
            rhs[i] = area[i] * direct[i];
            rhoMax = std::max(rhoMax, rho[i]);
        }
    }
    MRT_CHECK(rhoMax < 1.0, "albedo %g >= 1 reached the solver", rhoMax);

    // M x = D x - G x on active vertices (inactive ones stay zero).
    std::vector<double> gx(n);
    auto applyM = [&](const std::vector<double>& x, std::vector<double>& out) {
        transfer.multiply(x, gx);
        out.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            out[i] = diag[i] > 0 ? diag[i] * x[i] - gx[i] : 0.0;
    };
    auto precondition = [&](const std::vector<double>& r, std::vector<double>& z) {
        z.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            z[i] = diag[i] > 0 ? r[i] / diag[i] : 0.0;
    };

    // Start from one bounce of nothing: b = rho e_d.
    for (std::size_t i = 0; i < n; ++i)
        b[i] = diag[i] > 0 ? rho[i] * direct[i] : 0.0;
    std::vector<double> r(n), z, p, q;
    applyM(b, q);
    for (std::size_t i = 0; i < n; ++i)
        r[i] = rhs[i] - q[i];
    std::vector<double> zr;
    precondition(rhs, zr);
    const double rhsNorm = std::sqrt(dotProduct(rhs, zr));
    report = {};
    if (rhsNorm <= 0)
        return b;
    const double stop = settings.tolerance * (1.0 - rhoMax) / (1.0 + rhoMax) * rhsNorm;

    precondition(r, z);
    p = z;
    double rz = dotProduct(r, z);
    int it = 0;
    while (std::sqrt(std::max(rz, 0.0)) > stop && it < settings.maxIterations) {
        applyM(p, q);
        const double alpha = rz / dotProduct(p, q);
        for (std::size_t i = 0; i < n; ++i) {
            b[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        }
        precondition(r, z);
        const double rzNext = dotProduct(r, z);
        const double beta = rzNext / rz;
        rz = rzNext;
        for (std::size_t i = 0; i < n; ++i)
            p[i] = z[i] + beta * p[i];
        ++it;
    }
    report.iterations = it;
    report.relativeResidual = std::sqrt(std::max(rz, 0.0)) / rhsNorm;
    report.converged = std::sqrt(std::max(rz, 0.0)) <= stop;
    return b;
}

} // namespace

ReferenceSolution solveReference(const TransferMatrix& transfer, const std::vector<Vec3>& albedo,
                                 const std::vector<Vec3>& direct,
                                 const ReferenceSettings& settings) {
    const std::size_t n = transfer.size();
    MRT_CHECK(albedo.size() == n && direct.size() == n, "sizes %zu %zu %zu", albedo.size(),
              direct.size(), n);
    ReferenceSolution solution;
    solution.indirect.assign(n, Vec3{});
    const auto& area = transfer.areas();
    std::vector<double> rho(n), ed(n), gathered;
    for (int c = 0; c < 3; ++c) {
        for (std::size_t i = 0; i < n; ++i) {
            rho[i] = albedo[i][c];
            ed[i] = direct[i][c];
        }
        const std::vector<double> b = solveChannel(transfer, rho, ed, settings, solution.channels[c]);
        // Gather the converged radiosity: e_ind = A^-1 G b.
        transfer.multiply(b, gathered);
        for (std::size_t i = 0; i < n; ++i)
            solution.indirect[i][c] = gathered[i] / area[i];
    }
    return solution;
}

} // namespace mrt
