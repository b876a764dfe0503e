#pragma once

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string_view>

namespace mrt {

/// The three ways of choosing a module's basis (CEDEC 2012, after Loos et al. 2011).
enum class BasisType : std::uint8_t {
    Hybrid = 0,        ///< SVD of L_d, then of T U_d S_d: best indirect light (the default)
    DirectFirst = 1,   ///< SVD of L_d; B_ind = T B_d: best direct light
    IndirectFirst = 2, ///< SVD of L_ind = T L_d; B_d = L_d V_ind: direct fitted by least squares
};
inline constexpr int kBasisTypeCount = 3;
inline constexpr std::array<BasisType, kBasisTypeCount> kAllBasisTypes = {
    BasisType::Hybrid, BasisType::DirectFirst, BasisType::IndirectFirst};

/// File and flag name of a basis type: "hybrid", "direct", "indirect".
const char* basisTypeName(BasisType type);
std::optional<BasisType> basisTypeFromName(std::string_view name);

/// Settings of the basis construction.
struct BasisSettings {
    int kMax = 64; ///< basis vectors kept (fewer when the rank is lower)
    /// Relative floor on the prior's singular values, sigma_i >= priorFloor * sigma_1. Directions
    /// the prior never lit keep this small weight, so a full-rank basis still spans every
    /// direct light (held-out ones too) while truncated ones rank the prior's directions first.
    double priorFloor = 1e-6;
    /// Relative truncation threshold: a basis vector whose singular value is below
    /// truncation * sigma_1 is dropped. The projection divides by these singular values, so
    /// this bounds the amplification of B_d+ to 1 / truncation relative to the largest one.
    double truncation = 1e-12;
};

/// One module basis in double, area weights folded in so that at run time
/// w = coeffFromDirect * e_d and e_ind = indirectFromCoeff * w (irradiance in W/m^2).
/// Columns (rows of coeffFromDirect) are ordered by importance: truncating to k keeps the first
/// k. For the indirect-first basis the projection depends on k (least squares on the first k
/// direct columns) and is computed by projectionForRank().
struct ModuleBasis {
    BasisType type = BasisType::Hybrid;
    Eigen::MatrixXd directFromCoeff;   ///< B_d, vertices x kMax: the direct light each coefficient stands for
    Eigen::MatrixXd indirectFromCoeff; ///< B_ind = T B_d, vertices x kMax
    Eigen::MatrixXd coeffFromDirect;   ///< B_d+, kMax x vertices (empty for IndirectFirst)
    Eigen::VectorXd singularValues;    ///< of the SVD that ranks the columns
    Eigen::VectorXd area;              ///< vertex areas, m^2 (defines the least-squares norm)

    int kMax() const { return static_cast<int>(directFromCoeff.cols()); }
    /// B_d+ for the first k columns (k <= kMax).
    Eigen::MatrixXd projectionForRank(int k) const;
};

/// Build the three bases of one module and colour channel from its in-module transfer T
/// (vertices x vertices), the prior's direct-light samples (vertices x samples) and the
/// vertex areas. SVDs run in the area-weighted norm on unit-norm samples, so the basis
/// minimises the area-weighted error and a light's brightness does not change its weight.
std::array<ModuleBasis, kBasisTypeCount> buildModuleBases(const Eigen::MatrixXd& transfer,
                                                          const Eigen::MatrixXd& prior,
                                                          const Eigen::VectorXd& area,
                                                          const BasisSettings& settings);

} // namespace mrt
