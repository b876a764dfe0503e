#pragma once

#include "mrt/geometry/ModuleMesh.h"

#include <Eigen/Core>

#include <array>
#include <optional>

namespace mrt {

/// Resolution of the light field on an interface (an open side, a square of the cell's size).
struct InterfaceSettings {
    int positions = 4;   ///< position bins per edge of the square (positions^2 in all)
    /// Direction bins per edge of the projected-hemisphere square. Light runs along corridors
    /// at grazing angles, so direction matters more than position: on maze16 (depth 2, k 16,
    /// rays 6) 4 directions give rel_rmse 0.072, 6 give 0.060 at 2.5x the precompute time.
    int directions = 6;
    int basis = 16;      ///< SVD basis vectors of the field (its compressed size; 24 lowers
                         ///< maze16's error from 0.060 to 0.058 at twice the propagation cost)
    /// Jittered rays per bin and per dimension (raysPerBin^4 in all). Pin deposits each ray's
    /// flux on one patch, so too few rays show as per-vertex noise in the light a module
    /// receives: on maze16, 4 rays give 0.068, 6 give 0.060, 8 give 0.0595 (directions 6).
    int raysPerBin = 6;

    int binCount() const { return positions * positions * directions * directions; }
};

/// Which way light turns crossing an empty cell: leaving through the opposite side, the side
/// to the left or to the right of its travel.
enum class Turn : std::uint8_t { Straight = 0, Left = 1, Right = 2 };
inline constexpr int kTurnCount = 3;

/// The exit side of light entering a cell through `entry` (a side of that cell) and turning.
Side exitSide(Side entry, Turn turn);
/// The turn from entry side to exit side; empty when they are the same side.
std::optional<Turn> turnBetween(Side entry, Side exit);

/// A frame on a side's square, in the cell frame: p(a, h) = origin + s (a right + h up) for
/// a, h in [0, 1]; light travels along +inward (into the receiving cell).
struct SideFrame {
    Vec3 origin, right, up{0, 1, 0}, inward;
};
/// Frame of light entering a cell through `side`: right is the right hand of someone inside
/// looking out through the side.
SideFrame entryFrame(Side side, double cellSize);
/// Frame of light leaving a cell through `side`, as the receiving neighbour sees it (its entry
/// frame), in this cell's coordinates.
SideFrame exitFrame(Side side, double cellSize);
/// Shirley-Chiu concentric map, [-1, 1]^2 -> unit disk (equal areas), and its inverse: how
/// field directions are binned (the disk is the projected hemisphere).
void squareToDisk(double a, double b, double& x, double& y);
void diskToSquare(double x, double y, double& a, double& b);
/// Bin index of a field sample: square position (a, h) and direction square (u, v), in [0, 1].
int fieldBinIndex(const InterfaceSettings& settings, double a, double h, double u, double v);

/// Light field of an interface, in the frame of the cell it enters: radiance (W/m^2/sr)
/// averaged over bins of position on the square x incoming direction. Directions are binned
/// on the concentric map of the projected hemisphere, so every bin has the same area and
/// projected solid angle (pi / directions^2). Because the frame is that of the receiving
/// cell, the field a module sends through a side is the field its neighbour receives: no
/// conversion at the interface. Rotation only permutes sides.
///
/// Operators, per module type and open side of it, in the module's frame, reduced onto the
/// field's SVD basis U_f (bins x basis, orthonormal):
///   fieldFromRadiosity (Pout): U_f^T Pout, radiosity at the module's vertices (W/m^2) ->
///     coefficients of the field the module sends through the side;
///   irradianceFromField (Pin): Pin U_f, coefficients of the field entering through the side
///     -> irradiance at the module's vertices (W/m^2), only where the light lands on the
///     module's surfaces (what leaves through another open side is not its light);
/// and per turn, for any cell:
///   through (Pthrough): U_f^T Pthrough U_f, the field entering an empty cell through one
///     side -> the field leaving through the exit side without touching a surface.
struct InterfaceOperators {
    InterfaceSettings settings;
    Eigen::MatrixXd fieldBasis;       ///< U_f, bins x basis
    Eigen::VectorXd fieldSingularValues;
    /// [type][local side]; empty matrices where the side is a wall.
    std::array<std::array<Eigen::MatrixXd, 4>, kModuleTypeCount> fieldFromRadiosity;
    std::array<std::array<Eigen::MatrixXd, 4>, kModuleTypeCount> irradianceFromField;
    std::array<Eigen::MatrixXd, kTurnCount> through; ///< basis x basis, per Turn

    int basisSize() const { return static_cast<int>(fieldBasis.cols()); }
};

/// The full-bin operators of one module type and open side (before reduction): Pout
/// (bins x vertices) and Pin (vertices x bins). Exposed for tests.
struct InterfaceBinOperators {
    Eigen::MatrixXd fieldFromRadiosity;  ///< bins x vertices
    Eigen::MatrixXd irradianceFromField; ///< vertices x bins
};
InterfaceBinOperators computeInterfaceBinOperators(const ModuleMesh& mesh, Side side,
                                                   const InterfaceSettings& settings);
/// Pthrough of one turn at full bins (bins x bins).
Eigen::MatrixXd computeThroughBinOperator(Turn turn, double cellSize,
                                          const InterfaceSettings& settings);

/// Everything above for the five module types. The field basis is the SVD of the fields the
/// modules send when lit by their default priors (and those fields carried through empty
/// cells), so it spans what actually crosses interfaces. Deterministic.
InterfaceOperators computeInterfaceOperators(int resolution, double cellSize,
                                             const InterfaceSettings& settings,
                                             int priorSamples);

} // namespace mrt
