// Every SVD of the project lives in this file: one BDCSVD instantiation costs ~20 s of
// compile time, so it must not sit in a header.
#include "mrt/precompute/ModuleBasis.h"

#include "mrt/util/Check.h"

#include <Eigen/SVD>

#include <algorithm>

namespace mrt {

const char* basisTypeName(BasisType type) {
    switch (type) {
    case BasisType::Hybrid: return "hybrid";
    case BasisType::DirectFirst: return "direct";
    case BasisType::IndirectFirst: return "indirect";
    }
    return "?";
}

std::optional<BasisType> basisTypeFromName(std::string_view name) {
    for (BasisType t : kAllBasisTypes)
        if (name == basisTypeName(t))
            return t;
    return std::nullopt;
}

namespace {

/// Number of leading singular values at or above `relative` times the largest, capped at kMax.
int keptRank(const Eigen::VectorXd& sigma, double relative, int kMax) {
    if (sigma.size() == 0 || sigma(0) <= 0)
        return 0;
    int k = 0;
    while (k < sigma.size() && k < kMax && sigma(k) >= relative * sigma(0))
        ++k;
    return k;
}

} // namespace

Eigen::MatrixXd ModuleBasis::projectionForRank(int k) const {
    MRT_CHECK(k >= 0 && k <= kMax(), "rank %d of %d", k, kMax());
    if (type != BasisType::IndirectFirst)
        return coeffFromDirect.topRows(k);
    // Least squares in the area-weighted norm: w = argmin |W^1/2 (B_d w - e_d)|, through an SVD
    // of the k weighted columns; directions below 1e-12 of the largest are left out.
    const Eigen::VectorXd sq = area.cwiseSqrt();
    const Eigen::MatrixXd weighted = sq.asDiagonal() * directFromCoeff.leftCols(k);
    Eigen::BDCSVD<Eigen::MatrixXd> svd(weighted, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
    for (Eigen::Index i = 0; i < s.size(); ++i)
        if (s(i) > 1e-12 * s(0))
            inv(i) = 1.0 / s(i);
    return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose() * sq.asDiagonal();
}

std::array<ModuleBasis, kBasisTypeCount> buildModuleBases(const Eigen::MatrixXd& transfer,
                                                          const Eigen::MatrixXd& prior,
                                                          const Eigen::VectorXd& area,
                                                          const BasisSettings& settings) {
    const Eigen::Index n = transfer.rows();
    MRT_CHECK(transfer.cols() == n && prior.rows() == n && area.size() == n,
              "T %ldx%ld, prior %ld rows, %ld areas", static_cast<long>(n),
              static_cast<long>(transfer.cols()), static_cast<long>(prior.rows()),
              static_cast<long>(area.size()));
    MRT_CHECK(settings.kMax >= 1 && prior.cols() >= 1, "kMax %d, %ld samples", settings.kMax,
              static_cast<long>(prior.cols()));

    // Work in the area-weighted norm: x~ = W^1/2 x, T~ = W^1/2 T W^-1/2.
    const Eigen::VectorXd sq = area.cwiseSqrt();
    const Eigen::VectorXd isq = sq.cwiseInverse();
    const Eigen::MatrixXd tw = sq.asDiagonal() * transfer * isq.asDiagonal();
    // Unit-norm samples: a light's shape matters, not how close it was to a surface.
    Eigen::MatrixXd lw = sq.asDiagonal() * prior;
    for (Eigen::Index c = 0; c < lw.cols(); ++c) {
        const double norm = lw.col(c).norm();
        MRT_CHECK(norm > 0, "prior sample %ld is all zero", static_cast<long>(c));
        lw.col(c) /= norm;
    }

    std::array<ModuleBasis, kBasisTypeCount> out;
    for (std::size_t b = 0; b < out.size(); ++b) {
        out[b].type = kAllBasisTypes[b];
        out[b].area = area;
    }

    // SVD of the direct-light samples, with the full left basis so that directions the prior
    // never lit are still there (with floored weight).
    Eigen::BDCSVD<Eigen::MatrixXd> direct(lw, Eigen::ComputeFullU);
    const Eigen::MatrixXd& ud = direct.matrixU();
    Eigen::VectorXd sigmaD = Eigen::VectorXd::Zero(n);
    sigmaD.head(direct.singularValues().size()) = direct.singularValues();

    // Direct-first: B_d = U_d (orthonormal in the weighted norm), B_d+ = U_d^T, B_ind = T B_d.
    {
        ModuleBasis& basis = out[static_cast<int>(BasisType::DirectFirst)];
        const int k = static_cast<int>(std::min<Eigen::Index>(settings.kMax, n));
        basis.directFromCoeff = isq.asDiagonal() * ud.leftCols(k);
        basis.coeffFromDirect = ud.leftCols(k).transpose() * sq.asDiagonal();
        basis.indirectFromCoeff = transfer * basis.directFromCoeff;
        basis.singularValues = sigmaD.head(k);
    }

    // Hybrid: SVD of T~ U_d S'_d = U_m S_m V_m^T with S'_d the floored direct singular values.
    // B_ind = U_m S_m, B_d = U_d S'_d V_m, and B_d+ = V_m^T S'_d^-1 U_d^T, evaluated as
    // S_m^-1 U_m^T T~ (equal because U_d is complete): no division by a tiny S'_d.
    {
        ModuleBasis& basis = out[static_cast<int>(BasisType::Hybrid)];
        const double floor = settings.priorFloor * sigmaD(0);
        const Eigen::VectorXd sigmaFloored = sigmaD.cwiseMax(floor);
        const Eigen::MatrixXd lind = tw * ud * sigmaFloored.asDiagonal();
        Eigen::BDCSVD<Eigen::MatrixXd> svd(lind, Eigen::ComputeThinU | Eigen::ComputeThinV);
        const int k = keptRank(svd.singularValues(), settings.truncation, settings.kMax);
        const Eigen::MatrixXd um = svd.matrixU().leftCols(k);
        const Eigen::VectorXd sm = svd.singularValues().head(k);
        basis.indirectFromCoeff = isq.asDiagonal() * um * sm.asDiagonal();
        basis.directFromCoeff =
            isq.asDiagonal() * ud * sigmaFloored.asDiagonal() * svd.matrixV().leftCols(k);
        basis.coeffFromDirect =
            sm.cwiseInverse().asDiagonal() * um.transpose() * sq.asDiagonal() * transfer;
        basis.singularValues = sm;
    }

    // Indirect-first: SVD of the indirect samples L_ind~ = T~ L_d~ = U S V^T. B_ind = U S,
    // B_d = L_d~ V (so T B_d = B_ind), and the projection fits e_d by least squares.
    {
        ModuleBasis& basis = out[static_cast<int>(BasisType::IndirectFirst)];
        const Eigen::MatrixXd lind = tw * lw;
        Eigen::BDCSVD<Eigen::MatrixXd> svd(lind, Eigen::ComputeThinU | Eigen::ComputeThinV);
        const int k = keptRank(svd.singularValues(), settings.truncation, settings.kMax);
        const Eigen::VectorXd s = svd.singularValues().head(k);
        basis.indirectFromCoeff = isq.asDiagonal() * svd.matrixU().leftCols(k) * s.asDiagonal();
        basis.directFromCoeff = isq.asDiagonal() * lw * svd.matrixV().leftCols(k);
        basis.singularValues = s;
    }
    return out;
}

} // namespace mrt
