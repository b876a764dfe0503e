// Light crossing an interface, checked against brute-force Embree transport in a real
// two-cell level: a lit dead end sends its radiosity through its opening into a neighbour.
// The operators (Pout, Pin, Pthrough) bin the light on the opening; the brute force traces
// random cosine-weighted rays from every patch of the dead end through the level's geometry
// and sorts them by where they end. Both see the same piecewise-constant radiosity, so what
// differs is the binning of the field (and sampling noise, ~0.3 % here).
#include "TestLevels.h"

#include "mrt/precompute/InterfaceField.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

using namespace mrt;

namespace {

constexpr int kResolution = 4;
constexpr double kCell = 4.0;
constexpr double kPi = std::numbers::pi;
constexpr double kRho = 0.5;

/// Where the brute-force rays from the source cell ended, as power (W).
struct BruteForce {
    double emitted = 0;  ///< all power leaving the source's surfaces
    double crossed = 0;  ///< through the source's opening into the receiver
    double landed = 0;   ///< on the receiver's surfaces
    std::array<double, 4> escaped{}; ///< out of the receiver through its world side
};

/// The side of the receiver's box (cell (0, 0): x, z in [0, s]) a ray from `o` along `d`
/// leaves through.
Side exitSideOfCell(const Vec3& o, const Vec3& d) {
    double best = 1e300;
    Side side = Side::North;
    auto consider = [&](double t, Side s) {
        if (t > 0 && t < best) {
            best = t;
            side = s;
        }
    };
    if (d.z < 0)
        consider((0 - o.z) / d.z, Side::North);
    if (d.z > 0)
        consider((kCell - o.z) / d.z, Side::South);
    if (d.x > 0)
        consider((kCell - o.x) / d.x, Side::East);
    if (d.x < 0)
        consider((0 - o.x) / d.x, Side::West);
    return side;
}

/// Random cosine-weighted rays from every patch of cell `source`, radiosity `radiosity`
/// (W/m^2, constant over each vertex's patch), traced through the whole level.
BruteForce traceFrom(const LevelMesh& mesh, const RayScene& scene, int source, int receiver,
                     const std::vector<double>& radiosity, int raysPerPatch) {
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    BruteForce out;
    const int first = mesh.cellFirstVertex(source);
    for (int i = 0; i < mesh.cellVertexCount(source); ++i) {
        const AxisRect p = mesh.patch(static_cast<std::size_t>(first + i));
        const double power = radiosity[i] * p.area();
        if (power <= 0)
            continue;
        out.emitted += power;
        const int a0 = tangentAxis(p.axis, 0), a1 = tangentAxis(p.axis, 1);
        Vec3 t0, t1;
        t0[a0] = 1;
        t1[a1] = 1;
        const Vec3 n = p.normal();
        const double each = power / raysPerPatch;
        for (int r = 0; r < raysPerPatch; ++r) {
            const Vec3 origin = p.point(p.lo[0] + u01(rng) * (p.hi[0] - p.lo[0]),
                                        p.lo[1] + u01(rng) * (p.hi[1] - p.lo[1])) +
                                n * (kRayOffsetRelative * kCell);
            double x, y;
            squareToDisk(2 * u01(rng) - 1, 2 * u01(rng) - 1, x, y);
            const Vec3 d = t0 * x + t1 * y + n * std::sqrt(std::max(0.0, 1 - x * x - y * y));
            ShadowRay ray{};
            for (int c = 0; c < 3; ++c) {
                ray.origin[c] = static_cast<float>(origin[c]);
                ray.direction[c] = static_cast<float>(d[c]);
            }
            ray.length = 1e6f;
            const auto hit = scene.intersect(ray);
            if (hit) {
                const int cell = mesh.vertices()[mesh.triangles()[hit->triangle][0]].cell;
                if (cell == receiver) {
                    out.crossed += each;
                    out.landed += each;
                }
            } else {
                // Nothing hit: the ray crossed into the receiver and left it.
                out.crossed += each;
                out.escaped[static_cast<int>(exitSideOfCell(origin, d))] += each;
            }
        }
    }
    return out;
}

/// A dead end (cell 1, opening north) lit by a point light, joined to `receiver` at cell 0
/// (rotation 0, so world and module frames agree up to the cell offset).
struct TwoCells {
    Level level;
    LevelMesh mesh;
    std::vector<double> radiosity; ///< of the dead end's vertices: rho x direct irradiance
    Eigen::VectorXd localRadiosity; ///< the same, by module vertex (for Pout)
};

TwoCells twoCells(ModuleType receiver) {
    Level level = test::uniformLevel(
        {test::cell(0, 0, receiver, 0), test::cell(0, 1, ModuleType::DeadEnd, 0)}, kRho);
    level.lights.push_back(test::pointLight({2.6, 2.9, 6.3}, {40, 40, 40}));
    LevelMesh mesh(level, kResolution);
    const RayScene scene(mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    std::vector<double> radiosity;
    Eigen::VectorXd local = Eigen::VectorXd::Zero(mesh.cellVertexCount(1));
    for (int i = 0; i < mesh.cellVertexCount(1); ++i) {
        const LevelVertex& v = mesh.vertices()[mesh.cellFirstVertex(1) + i];
        radiosity.push_back(kRho * direct[mesh.cellFirstVertex(1) + i].x);
        local(v.local) = radiosity.back();
    }
    return {std::move(level), std::move(mesh), std::move(radiosity), std::move(local)};
}

double binEtendue(const InterfaceSettings& s) {
    return (kCell / s.positions) * (kCell / s.positions) * kPi / (s.directions * s.directions);
}

double landedPower(const ModuleMesh& mesh, const Eigen::VectorXd& irradiance) {
    double p = 0;
    for (Eigen::Index v = 0; v < irradiance.size(); ++v)
        p += mesh.vertices()[v].area * irradiance(v);
    return p;
}

} // namespace

TEST(InterfaceTransport, EnergyThroughAnInterfaceMatchesBruteForce) {
    // Pout puts power into the dead end's opening; Pin delivers part of it to the corridor's
    // surfaces and the rest escapes through the corridor's far opening. Each part against
    // Embree rays through the level: 1 %.
    const InterfaceSettings s;
    const TwoCells two = twoCells(ModuleType::Corridor);
    const RayScene scene(two.mesh);
    const BruteForce bf = traceFrom(two.mesh, scene, 1, 0, two.radiosity, 4096);

    const ModuleMesh deadEnd(ModuleType::DeadEnd, kResolution, kCell);
    const ModuleMesh corridor(ModuleType::Corridor, kResolution, kCell);
    const InterfaceBinOperators out = computeInterfaceBinOperators(deadEnd, Side::North, s);
    const InterfaceBinOperators in = computeInterfaceBinOperators(corridor, Side::South, s);
    const Eigen::VectorXd field = out.fieldFromRadiosity * two.localRadiosity;
    const double sent = field.sum() * binEtendue(s);
    const double delivered = landedPower(corridor, in.irradianceFromField * field);
    const double escaped = sent - delivered;
    const double bfEscaped = bf.escaped[0] + bf.escaped[1] + bf.escaped[2] + bf.escaped[3];
    std::printf("emitted %.3f W; into the field: Pout %.4f, rays %.4f; landed: Pin %.4f, rays "
                "%.4f; escaped: %.4f, rays %.4f\n",
                bf.emitted, sent, bf.crossed, delivered, bf.landed, escaped, bfEscaped);
    EXPECT_GT(bf.crossed, 0.1 * bf.emitted); // the opening matters: not a vacuous check
    EXPECT_GT(bfEscaped, 0.05 * bf.crossed);
    EXPECT_NEAR(sent, bf.crossed, 0.01 * bf.crossed);
    EXPECT_NEAR(delivered, bf.landed, 0.01 * bf.crossed);
    EXPECT_NEAR(escaped, bfEscaped, 0.01 * bf.crossed);
    // Only the north opening of the corridor lets light out.
    EXPECT_NEAR(bfEscaped, bf.escaped[static_cast<int>(Side::North)], 1e-12);

    // The reduced operators (U_f, what the runtime uses) keep the flux exactly (the uniform
    // field is in the basis) and the split within a few per cent.
    const InterfaceOperators ops = computeInterfaceOperators(kResolution, kCell, s, 600);
    const int de = static_cast<int>(ModuleType::DeadEnd), co = static_cast<int>(ModuleType::Corridor);
    const Eigen::VectorXd coeff = ops.fieldFromRadiosity[de][0] * two.localRadiosity;
    const double sentReduced = (ops.fieldBasis * coeff).sum() * binEtendue(s);
    const double deliveredReduced =
        landedPower(corridor, ops.irradianceFromField[co][static_cast<int>(Side::South)] * coeff);
    std::printf("reduced (%d basis vectors): into the field %.4f, landed %.4f\n", ops.basisSize(),
                sentReduced, deliveredReduced);
    EXPECT_NEAR(sentReduced, sent, 1e-9 * sent);
    EXPECT_NEAR(deliveredReduced, bf.landed, 0.03 * bf.crossed);
}

TEST(InterfaceTransport, ThroughMatricesMatchBruteForceAcrossACell) {
    // The field the dead end sends enters an open cross; what leaves through the opposite,
    // left and right openings without touching the floor or ceiling is Pthrough straight,
    // left and right. Each against Embree rays: 2 % of what entered.
    const InterfaceSettings s;
    const TwoCells two = twoCells(ModuleType::Cross);
    const RayScene scene(two.mesh);
    const BruteForce bf = traceFrom(two.mesh, scene, 1, 0, two.radiosity, 4096);

    const ModuleMesh deadEnd(ModuleType::DeadEnd, kResolution, kCell);
    const ModuleMesh cross(ModuleType::Cross, kResolution, kCell);
    const Eigen::VectorXd field =
        computeInterfaceBinOperators(deadEnd, Side::North, s).fieldFromRadiosity *
        two.localRadiosity;
    const double sent = field.sum() * binEtendue(s);
    const double landed = landedPower(
        cross, computeInterfaceBinOperators(cross, Side::South, s).irradianceFromField * field);
    std::printf("entered %.4f (rays %.4f); landed %.4f (rays %.4f)\n", sent, bf.crossed, landed,
                bf.landed);
    EXPECT_NEAR(landed, bf.landed, 0.02 * bf.crossed);
    double through = 0;
    for (Turn turn : {Turn::Straight, Turn::Left, Turn::Right}) {
        const double op =
            (computeThroughBinOperator(turn, kCell, s) * field).sum() * binEtendue(s);
        // Light enters the cross through its south side; the turn names its exit side.
        const double rays = bf.escaped[static_cast<int>(exitSide(Side::South, turn))];
        std::printf("turn %d: Pthrough %.4f, rays %.4f (%.2f %% of what entered)\n",
                    static_cast<int>(turn), op, rays, 100 * rays / bf.crossed);
        EXPECT_GT(rays, 0.02 * bf.crossed);
        EXPECT_NEAR(op, rays, 0.02 * bf.crossed) << "turn " << static_cast<int>(turn);
        through += op;
    }
    // Every ray that entered landed or left by one of the three other openings.
    EXPECT_NEAR(landed + through, sent, 1e-9 * sent);
    EXPECT_NEAR(bf.escaped[static_cast<int>(Side::South)], 0.0, 1e-12);
}
