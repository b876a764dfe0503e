// Interface light fields: Pin, Pout and Pthrough conserve what they must, exactly where every
// ray is accounted for and within sampling noise where two ray sets are compared.
#include "mrt/precompute/InterfaceField.h"

#include <gtest/gtest.h>

#include <numbers>

using namespace mrt;

namespace {

constexpr double kCell = 4.0;
constexpr double kPi = std::numbers::pi;

InterfaceSettings smallSettings() {
    InterfaceSettings s;
    s.positions = 3;
    s.directions = 3;
    s.basis = 24;
    s.raysPerBin = 3;
    return s;
}

/// Radiance 1 in a bin carries its etendue: bin area times projected solid angle.
double binEtendue(const InterfaceSettings& s) {
    return (kCell / s.positions) * (kCell / s.positions) * kPi / (s.directions * s.directions);
}

Eigen::VectorXd areas(const ModuleMesh& mesh) {
    Eigen::VectorXd a(mesh.vertices().size());
    for (Eigen::Index i = 0; i < a.size(); ++i)
        a(i) = mesh.vertices()[i].area;
    return a;
}

} // namespace

TEST(InterfaceField, TurnsNameTheExitSides) {
    // Entering through north the light travels south: its left is east, its right west.
    EXPECT_EQ(exitSide(Side::North, Turn::Straight), Side::South);
    EXPECT_EQ(exitSide(Side::North, Turn::Left), Side::East);
    EXPECT_EQ(exitSide(Side::North, Turn::Right), Side::West);
    for (Side e : kAllSides) {
        EXPECT_FALSE(turnBetween(e, e));
        for (Turn t : {Turn::Straight, Turn::Left, Turn::Right})
            EXPECT_EQ(turnBetween(e, exitSide(e, t)), t);
    }
}

TEST(InterfaceField, DeadEndReceivesAndSendsEverything) {
    // A dead end has one opening: every ray entering lands on a surface, and every ray
    // leaving comes from one.
    const InterfaceSettings s = smallSettings();
    const ModuleMesh mesh(ModuleType::DeadEnd, 4, kCell);
    const InterfaceBinOperators ops = computeInterfaceBinOperators(mesh, Side::North, s);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(s.binCount());
    // Uniform radiance 1 through the square: flux pi s^2 enters, all of it lands.
    const double landed = areas(mesh).dot(ops.irradianceFromField * ones);
    EXPECT_NEAR(landed, kPi * kCell * kCell, 1e-9 * landed);
    // Uniform radiosity 1: radiance 1 / pi leaves in every bin.
    const Eigen::VectorXd radiance =
        ops.fieldFromRadiosity * Eigen::VectorXd::Ones(mesh.vertices().size());
    for (Eigen::Index b = 0; b < radiance.size(); ++b)
        EXPECT_NEAR(radiance(b), 1 / kPi, 1e-12);
}

TEST(InterfaceField, CrossLetsLightThroughAndFluxIsConserved) {
    // Light entering an open cross lands on the floor or ceiling or leaves through one of the
    // three other sides: the four parts sum to what entered, exactly.
    const InterfaceSettings s = smallSettings();
    const ModuleMesh mesh(ModuleType::Cross, 4, kCell);
    const Side entry = Side::North;
    const InterfaceBinOperators ops = computeInterfaceBinOperators(mesh, entry, s);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(s.binCount());
    const double in = kPi * kCell * kCell;
    const double landed = areas(mesh).dot(ops.irradianceFromField * ones);
    double through[kTurnCount];
    for (int t = 0; t < kTurnCount; ++t)
        through[t] = (computeThroughBinOperator(static_cast<Turn>(t), kCell, s) * ones).sum() *
                     binEtendue(s);
    EXPECT_NEAR(landed + through[0] + through[1] + through[2], in, 1e-9 * in);
    EXPECT_GT(landed, 0.3 * in);
    EXPECT_GT(through[0], 0.05 * in);
    // Left and right are mirror images: equal up to the jitter of the sampling.
    EXPECT_NEAR(through[1], through[2], 0.03 * through[1]);
}

TEST(InterfaceField, PinAndPoutAreReciprocal) {
    // The flux a face receives from uniform radiance through the opening, divided by the
    // etendue, equals pi times the radiance the face sends out per unit radiosity: both are
    // the interface-to-face form factor. Two independent jittered ray sets: a few per cent.
    const InterfaceSettings s = smallSettings();
    const ModuleMesh mesh(ModuleType::Corner, 4, kCell);
    const InterfaceBinOperators ops = computeInterfaceBinOperators(mesh, Side::East, s);
    const Eigen::VectorXd a = areas(mesh);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(s.binCount());
    const Eigen::VectorXd fluxIn = a.cwiseProduct(ops.irradianceFromField * ones);
    const Eigen::RowVectorXd out = ones.transpose() * ops.fieldFromRadiosity;
    for (std::size_t f = 0; f < mesh.faces().size(); ++f) {
        const ModuleFace& face = mesh.faces()[f];
        const int count = (mesh.resolution() + 1) * (mesh.resolution() + 1);
        const double received = fluxIn.segment(face.firstVertex, count).sum() / binEtendue(s);
        const double sent = kPi * out.segment(face.firstVertex, count).sum();
        EXPECT_NEAR(received, sent, 0.05 * std::max(received, sent) + 1e-9) << "face " << f;
    }
}

TEST(InterfaceField, ReducedOperatorsUseAnOrthonormalFieldBasis) {
    const InterfaceSettings s = smallSettings();
    const InterfaceOperators ops = computeInterfaceOperators(3, kCell, s, 300);
    ASSERT_EQ(ops.basisSize(), s.basis);
    const Eigen::MatrixXd gram = ops.fieldBasis.transpose() * ops.fieldBasis;
    EXPECT_LT((gram - Eigen::MatrixXd::Identity(s.basis, s.basis)).cwiseAbs().maxCoeff(), 1e-10);
    // Singular values sorted, largest first.
    for (Eigen::Index i = 1; i < ops.fieldSingularValues.size(); ++i)
        EXPECT_LE(ops.fieldSingularValues(i), ops.fieldSingularValues(i - 1) * (1 + 1e-12));
    // Operators exist exactly for open sides.
    for (ModuleType t : kAllModuleTypes)
        for (Side side : kAllSides) {
            const bool open = openSidesAtRotation0(t).has(side);
            EXPECT_EQ(ops.fieldFromRadiosity[static_cast<int>(t)][static_cast<int>(side)].size() > 0,
                      open);
            EXPECT_EQ(ops.irradianceFromField[static_cast<int>(t)][static_cast<int>(side)].size() > 0,
                      open);
        }
    // Straight-through light keeps most of its energy in the basis: compare the reduced
    // operator with the full one on the dominant field basis vector.
    const Eigen::MatrixXd full = computeThroughBinOperator(Turn::Straight, kCell, s);
    const Eigen::VectorXd u0 = ops.fieldBasis.col(0);
    const Eigen::VectorXd exact = full * u0;
    const Eigen::VectorXd reduced = ops.fieldBasis * (ops.through[0] * (ops.fieldBasis.transpose() * u0));
    EXPECT_LT((exact - reduced).norm(), 0.2 * exact.norm());
}
