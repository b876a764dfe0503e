#include "mrt/precompute/InterfaceField.h"

#include "mrt/precompute/InModuleTransfer.h"
#include "mrt/precompute/LightingPrior.h"
#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace mrt {

Side exitSide(Side entry, Turn turn) {
    // Entering through `entry` the light travels away from it; turning left from that
    // heading is the side clockwise (seen from above) of the entry side.
    switch (turn) {
    case Turn::Straight: return rotateSide(entry, 180);
    case Turn::Left: return rotateSide(entry, 90);
    case Turn::Right: return rotateSide(entry, 270);
    }
    return entry;
}

std::optional<Turn> turnBetween(Side entry, Side exit) {
    for (Turn t : {Turn::Straight, Turn::Left, Turn::Right})
        if (exitSide(entry, t) == exit)
            return t;
    return std::nullopt;
}

namespace {

constexpr double kPi = std::numbers::pi;

/// Outward normal of a side in the cell frame.
Vec3 outward(Side side) {
    switch (side) {
    case Side::North: return {0, 0, -1};
    case Side::East: return {1, 0, 0};
    case Side::South: return {0, 0, 1};
    case Side::West: return {-1, 0, 0};
    }
    return {};
}

/// One jittered ray of a bin: its start on the square and its direction of travel.
struct BinRay {
    Vec3 origin;
    Vec3 direction;
};

/// Calls f(bin, ray) for raysPerBin^4 stratified, jittered rays per bin (fixed seed per bin).
template <typename F> void forEachBinRay(const InterfaceSettings& s, const SideFrame& frame,
                                         double cellSize, int bin, F&& f) {
    const int du = bin % s.directions;
    const int dv = (bin / s.directions) % s.directions;
    const int pi = (bin / (s.directions * s.directions)) % s.positions;
    const int pj = bin / (s.directions * s.directions * s.positions);
    std::mt19937 rng(0x9e3779b9u ^ static_cast<unsigned>(bin * 2654435761u));
    std::uniform_real_distribution<double> jitter(0.0, 1.0);
    const int r = s.raysPerBin;
    for (int ia = 0; ia < r; ++ia)
        for (int ih = 0; ih < r; ++ih)
            for (int iu = 0; iu < r; ++iu)
                for (int iv = 0; iv < r; ++iv) {
                    const double a = (pi + (ia + jitter(rng)) / r) / s.positions;
                    const double h = (pj + (ih + jitter(rng)) / r) / s.positions;
                    const double u = (du + (iu + jitter(rng)) / r) / s.directions;
                    const double v = (dv + (iv + jitter(rng)) / r) / s.directions;
                    double x, y;
                    squareToDisk(2 * u - 1, 2 * v - 1, x, y);
                    const double z = std::sqrt(std::max(0.0, 1 - x * x - y * y));
                    BinRay ray;
                    ray.origin = frame.origin + (frame.right * a + frame.up * h) * cellSize;
                    ray.direction = frame.right * x + frame.up * y + frame.inward * z;
                    f(ray);
                }
}

/// Where a ray from the boundary of the cell [0, s]^3 leaves it: the face axis and sign of
/// the exit plane and the exit point.
struct BoxExit {
    int axis = -1;
    int sign = 0; ///< +1: the plane at s, -1: the plane at 0
    Vec3 point;
};

BoxExit exitBox(const Vec3& p, const Vec3& d, double s) {
    BoxExit e;
    double best = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12)
            continue;
        const double t = ((d[a] > 0 ? s : 0.0) - p[a]) / d[a];
        if (t > 1e-9 * s && t < best) {
            best = t;
            e.axis = a;
            e.sign = d[a] > 0 ? 1 : -1;
        }
    }
    e.point = p + d * best;
    return e;
}

/// The side a box exit plane belongs to (empty for floor and ceiling).
std::optional<Side> sideOfExit(const BoxExit& e) {
    if (e.axis == 0)
        return e.sign > 0 ? Side::East : Side::West;
    if (e.axis == 2)
        return e.sign > 0 ? Side::South : Side::North;
    return std::nullopt;
}

/// The vertex whose patch holds a point on one of the module's faces, or -1 when the exit
/// plane is an open side.
class PatchLocator {
public:
    explicit PatchLocator(const ModuleMesh& mesh) : m_mesh(mesh) {
        for (std::size_t f = 0; f < mesh.faces().size(); ++f) {
            const AxisRect& r = mesh.faces()[f].rect;
            // The face lies on the plane at s when its normal points down the axis.
            m_face[r.axis][r.sign < 0 ? 1 : 0] = static_cast<int>(f);
        }
    }
    int vertexAt(const BoxExit& e) const {
        const int f = m_face[e.axis][e.sign > 0 ? 1 : 0];
        if (f < 0)
            return -1;
        const ModuleFace& face = m_mesh.faces()[f];
        const int n = m_mesh.resolution();
        const double h = m_mesh.cellSize() / n;
        auto index = [&](int which) {
            const double t = e.point[tangentAxis(face.rect.axis, which)];
            return std::clamp(static_cast<int>(std::lround(t / h)), 0, n);
        };
        return face.firstVertex + index(1) * (n + 1) + index(0);
    }

private:
    const ModuleMesh& m_mesh;
    int m_face[3][2] = {{-1, -1}, {-1, -1}, {-1, -1}};
};

} // namespace

SideFrame entryFrame(Side side, double s) {
    const Vec3 n = outward(side);
    const Vec3 r = cross(n, Vec3{0, 1, 0});
    const Vec3 centre = Vec3{s / 2, 0, s / 2} + n * (s / 2);
    return {centre - r * (s / 2), r, {0, 1, 0}, -n};
}

SideFrame exitFrame(Side side, double s) {
    const Vec3 n = outward(side);
    const Vec3 r = cross(n, Vec3{0, 1, 0});
    const Vec3 centre = Vec3{s / 2, 0, s / 2} + n * (s / 2);
    return {centre + r * (s / 2), -r, {0, 1, 0}, n};
}

void squareToDisk(double a, double b, double& x, double& y) {
    if (a == 0 && b == 0) {
        x = y = 0;
        return;
    }
    double r, phi;
    if (std::abs(a) > std::abs(b)) {
        r = a;
        phi = kPi / 4 * (b / a);
    } else {
        r = b;
        phi = kPi / 2 - kPi / 4 * (a / b);
    }
    x = r * std::cos(phi);
    y = r * std::sin(phi);
}

void diskToSquare(double x, double y, double& a, double& b) {
    const double r = std::sqrt(x * x + y * y);
    if (r == 0) {
        a = b = 0;
        return;
    }
    double phi = std::atan2(y, x);
    if (phi < -kPi / 4)
        phi += 2 * kPi;
    if (phi < kPi / 4) {
        a = r;
        b = phi * a / (kPi / 4);
    } else if (phi < 3 * kPi / 4) {
        b = r;
        a = -(phi - kPi / 2) * b / (kPi / 4);
    } else if (phi < 5 * kPi / 4) {
        a = -r;
        b = (phi - kPi) * a / (kPi / 4);
    } else {
        b = -r;
        a = -(phi - 3 * kPi / 2) * b / (kPi / 4);
    }
}

int fieldBinIndex(const InterfaceSettings& s, double a, double h, double u, double v) {
    auto cellOf = [](double t, int n) { return std::clamp(static_cast<int>(t * n), 0, n - 1); };
    const int pi = cellOf(a, s.positions), pj = cellOf(h, s.positions);
    const int du = cellOf(u, s.directions), dv = cellOf(v, s.directions);
    return ((pj * s.positions + pi) * s.directions + dv) * s.directions + du;
}

InterfaceBinOperators computeInterfaceBinOperators(const ModuleMesh& mesh, Side side,
                                                   const InterfaceSettings& settings) {
    MRT_CHECK(openSidesAtRotation0(mesh.type()).has(side), "%s has a wall at %s",
              moduleTypeName(mesh.type()), sideName(side));
    const double s = mesh.cellSize();
    const int bins = settings.binCount();
    const int n = static_cast<int>(mesh.vertices().size());
    const double raysPerBin = std::pow(settings.raysPerBin, 4);
    // Each ray of a bin carries radiance 1 over a share of the bin's area times projected
    // solid angle: (s / positions)^2 * (pi / directions^2) / rays.
    const double binEtendue =
        (s / settings.positions) * (s / settings.positions) * kPi /
        (settings.directions * settings.directions);
    const PatchLocator locate(mesh);

    InterfaceBinOperators out;
    out.fieldFromRadiosity = Eigen::MatrixXd::Zero(bins, n);
    out.irradianceFromField = Eigen::MatrixXd::Zero(n, bins);
    const SideFrame in = entryFrame(side, s);
    const SideFrame outFrame = exitFrame(side, s);
    parallelFor(static_cast<std::size_t>(bins), 16, [&](std::size_t begin, std::size_t end) {
        for (std::size_t b = begin; b < end; ++b) {
            const int bin = static_cast<int>(b);
            // Pin: light entering through the side lands on a patch (or leaves by another
            // opening, and is not this module's).
            forEachBinRay(settings, in, s, bin, [&](const BinRay& ray) {
                const int v = locate.vertexAt(exitBox(ray.origin, ray.direction, s));
                if (v >= 0)
                    out.irradianceFromField(v, bin) +=
                        binEtendue / raysPerBin / mesh.vertices()[v].area;
            });
            // Pout: the radiance leaving through the side along a ray is radiosity / pi of
            // the patch seen looking back along it.
            forEachBinRay(settings, outFrame, s, bin, [&](const BinRay& ray) {
                const int v = locate.vertexAt(exitBox(ray.origin, -ray.direction, s));
                if (v >= 0)
                    out.fieldFromRadiosity(bin, v) += 1.0 / (kPi * raysPerBin);
            });
        }
    });
    return out;
}

Eigen::MatrixXd computeThroughBinOperator(Turn turn, double cellSize,
                                          const InterfaceSettings& settings) {
    // By symmetry one entry side serves all: light enters an empty cell through north.
    const Side entry = Side::North;
    const Side exit = exitSide(entry, turn);
    const double s = cellSize;
    const int bins = settings.binCount();
    const double raysPerBin = std::pow(settings.raysPerBin, 4);
    const SideFrame in = entryFrame(entry, s);
    const SideFrame out = exitFrame(exit, s);
    Eigen::MatrixXd through = Eigen::MatrixXd::Zero(bins, bins);
    parallelFor(static_cast<std::size_t>(bins), 16, [&](std::size_t begin, std::size_t end) {
        for (std::size_t b = begin; b < end; ++b) {
            forEachBinRay(settings, in, s, static_cast<int>(b), [&](const BinRay& ray) {
                const BoxExit e = exitBox(ray.origin, ray.direction, s);
                if (sideOfExit(e) != exit)
                    return;
                // Radiance is constant along the ray; bins are equal, so the weight is the
                // fraction of the entry bin's rays landing in the exit bin.
                const Vec3 local = e.point - out.origin;
                const double a = dot(local, out.right) / s, h = dot(local, out.up) / s;
                double u, v;
                diskToSquare(dot(ray.direction, out.right), dot(ray.direction, out.up), u, v);
                const int target = fieldBinIndex(settings, a, h, 0.5 * (u + 1), 0.5 * (v + 1));
                through(target, static_cast<int>(b)) += 1.0 / raysPerBin;
            });
        }
    });
    return through;
}

InterfaceOperators computeInterfaceOperators(int resolution, double cellSize,
                                             const InterfaceSettings& settings,
                                             int priorSamples) {
    MRT_CHECK(settings.positions >= 1 && settings.directions >= 1 && settings.basis >= 1 &&
                  settings.raysPerBin >= 1,
              "interface settings %d %d %d %d", settings.positions, settings.directions,
              settings.basis, settings.raysPerBin);
    const int bins = settings.binCount();
    InterfaceOperators ops;
    ops.settings = settings;
    std::array<std::array<InterfaceBinOperators, 4>, kModuleTypeCount> full;
    std::array<Eigen::MatrixXd, kTurnCount> throughFull;
    for (int t = 0; t < kTurnCount; ++t)
        throughFull[t] = computeThroughBinOperator(static_cast<Turn>(t), cellSize, settings);

    // Gram matrix of unit-norm sample fields: what each module sends when lit by its prior
    // (direct radiosity shape and all-bounce shape), and the same carried through an empty
    // cell each way.
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(bins, bins);
    PriorSettings prior;
    prior.samples = priorSamples;
    for (ModuleType type : kAllModuleTypes) {
        const ModuleMesh mesh(type, resolution, cellSize);
        const Eigen::MatrixXd ld = buildLightingPrior(mesh, prior).matrix();
        const Eigen::MatrixXd t = computeInModuleTransfer(mesh, Materials{}).transfer[0];
        Eigen::MatrixXd shapes(ld.rows(), 2 * ld.cols());
        shapes << ld, t * ld;
        for (Side side : kAllSides) {
            if (!openSidesAtRotation0(type).has(side))
                continue;
            full[static_cast<int>(type)][static_cast<int>(side)] =
                computeInterfaceBinOperators(mesh, side, settings);
            Eigen::MatrixXd fields =
                full[static_cast<int>(type)][static_cast<int>(side)].fieldFromRadiosity * shapes;
            for (Eigen::Index c = 0; c < fields.cols(); ++c) {
                const double norm = fields.col(c).norm();
                if (norm > 0)
                    fields.col(c) /= norm;
            }
            gram.noalias() += fields * fields.transpose();
            for (const auto& th : throughFull) {
                Eigen::MatrixXd carried = th * fields;
                gram.noalias() += carried * carried.transpose();
            }
        }
    }
    // The first basis vector is the uniform field: bins have equal etendue, so a field's flux
    // is its sum, and with the constant in the span every projection keeps the flux exactly.
    // Without it each interface crossing lost ~0.1 % of the light, which a closed room of
    // albedo 0.99 (100 bounces) turned into 6 % too dark. The other vectors are the leading
    // eigenvectors of the Gram matrix with the constant projected out (left singular vectors
    // of the samples' non-uniform parts).
    const int f = std::min(settings.basis, bins);
    const Eigen::VectorXd uniform = Eigen::VectorXd::Constant(bins, 1.0 / std::sqrt(bins));
    const Eigen::MatrixXd deflate =
        Eigen::MatrixXd::Identity(bins, bins) - uniform * uniform.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(deflate * gram * deflate);
    ops.fieldBasis.resize(bins, f);
    ops.fieldBasis.col(0) = uniform;
    ops.fieldBasis.rightCols(f - 1) = eigen.eigenvectors().rightCols(f - 1).rowwise().reverse();
    ops.fieldSingularValues.resize(f);
    ops.fieldSingularValues(0) = std::sqrt(std::max(0.0, uniform.dot(gram * uniform)));
    ops.fieldSingularValues.tail(f - 1) =
        eigen.eigenvalues().tail(f - 1).reverse().cwiseMax(0.0).cwiseSqrt();

    for (ModuleType type : kAllModuleTypes)
        for (Side side : kAllSides) {
            const auto& bin = full[static_cast<int>(type)][static_cast<int>(side)];
            if (bin.fieldFromRadiosity.size() == 0)
                continue;
            ops.fieldFromRadiosity[static_cast<int>(type)][static_cast<int>(side)] =
                ops.fieldBasis.transpose() * bin.fieldFromRadiosity;
            ops.irradianceFromField[static_cast<int>(type)][static_cast<int>(side)] =
                bin.irradianceFromField * ops.fieldBasis;
        }
    for (int t = 0; t < kTurnCount; ++t)
        ops.through[t] = ops.fieldBasis.transpose() * throughFull[t] * ops.fieldBasis;
    return ops;
}

} // namespace mrt
