#include "mrt/runtime/LightProbes.h"

#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"
#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"
#include "runtime/Bf16Product.h"
#include "runtime/SmallProduct.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mrt {

/// Operators of one module type: S (probes * 9 x n), float.
struct LightProbes::TypeOps {
    Eigen::MatrixXf shFromRadiosity;
    int vertices = 0;
};

/// Folded operators of one variant and colour channel, local frame.
struct LightProbes::Channel {
    Eigen::VectorXf albedo; ///< rho at the module's vertices
    /// [S rho B_ind | S rho Pin_E + V_E for each open side E]: probes * 9 x (k + f S), on the
    /// state x = [w; c_E1; ...; c_ES] of the cell (S open sides in local side order). With
    /// ProbeDirect::Basis, [S rho B_d | ...] on x = [w0; w; c_E1; ...] (k more columns).
    Eigen::MatrixXf shFromState;
    /// The same packed for bfloat16 products, when MrtSettings::reconstruct is BFloat16
    /// (empty otherwise): reading the state is the probes' reconstruction.
    Bf16Operator shFromStateBf16;
};

struct LightProbes::Group {
    ModuleType type = ModuleType::Cross;
    SideSet open;
    int k = 0;
    int fieldSize = 0;
    int directColumns = 0; ///< k with ProbeDirect::Basis (the state starts with w0), else 0
    bool grey = false; ///< one albedo and basis for all three channels: channels[0] serves all
    std::array<Channel, 3> channels;
};

LightProbes::LightProbes(const Level& level, const LevelMesh& mesh, ModuleCache& cache,
                         const MrtSettings& mrt, const ProbeSettings& probes, const CacheLog& log)
    : m_settings(probes), m_grid(probes.grid), m_perCell(probes.grid * probes.grid * probes.grid),
      m_cellCount(static_cast<int>(level.cells.size())), m_cellSize(mesh.cellSize()),
      m_levelGrid(level) {
    MRT_CHECK(mesh.resolution() == cache.settings().resolution &&
                  mesh.cellSize() == cache.settings().cellSize,
              "mesh resolution %d, cache resolution %d", mesh.resolution(),
              cache.settings().resolution);
    m_ops = probeOperators(cache, probes, log);
    const ProbeOperators& ops = *m_ops;
    const auto interfaces = cache.interfaces(log);

    // Per quarter turn: how a placed module's probes and SH map to the world. The lattice
    // of a cell maps onto itself under rotation about the cell's vertical axis.
    auto latticeIndex = [&](double metres) {
        // The index whose coordinate is nearest (the lattice maps onto itself).
        int best = 0;
        for (int i = 1; i < m_grid; ++i)
            if (std::abs(probes.coordinate(i) * m_cellSize - metres) <
                std::abs(probes.coordinate(best) * m_cellSize - metres))
                best = i;
        return best;
    };
    for (int q = 0; q < 4; ++q) {
        const ModulePlacement place{0, 0, q * 90, m_cellSize};
        Eigen::Matrix3d worldFromLocal;
        for (int a = 0; a < 3; ++a) {
            Vec3 e;
            e[a] = 1;
            const Vec3 w = place.worldFromModuleDirection(e);
            worldFromLocal.col(a) = Eigen::Vector3d(w.x, w.y, w.z);
        }
        m_rotateSh[q] = shRotation(worldFromLocal).cast<float>();
        m_worldSlot[q].resize(m_perCell);
        for (int slot = 0; slot < m_perCell; ++slot) {
            const Vec3 w = place.worldFromModulePoint(ops.probePosition(slot));
            const int world =
                probeSlot(latticeIndex(w.x), latticeIndex(w.y), latticeIndex(w.z), m_grid);
            MRT_CHECK(world >= 0 && world < m_perCell, "probe slot %d -> %d", slot, world);
            m_worldSlot[q][slot] = world;
        }
    }

    // Cells by variant; per module type the view of the module's own surfaces.
    m_types.resize(kModuleTypeCount);
    m_cells.resize(level.cells.size());
    const LevelVariants grouped = levelVariants(level);
    const std::vector<ModuleVariant>& variants = grouped.variants;
    for (std::size_t c = 0; c < level.cells.size(); ++c) {
        const std::size_t g = static_cast<std::size_t>(grouped.ofCell[c]);
        const int type = static_cast<int>(variants[g].type);
        if (!m_types[type]) {
            auto t = std::make_unique<TypeOps>();
            t->shFromRadiosity = ops.types[type].shFromRadiosity.cast<float>();
            t->vertices = static_cast<int>(t->shFromRadiosity.cols());
            m_types[type] = std::move(t);
        }
        m_cells[c] = {static_cast<int>(g), type, level.cells[c].rotation / 90,
                      mesh.cellFirstVertex(static_cast<int>(c))};
    }
    m_order.resize(m_cells.size());
    for (std::size_t c = 0; c < m_cells.size(); ++c)
        m_order[c] = static_cast<int>(c);
    std::stable_sort(m_order.begin(), m_order.end(), [&](int a, int b) {
        return std::pair(m_cells[a].type, m_cells[a].group) <
               std::pair(m_cells[b].type, m_cells[b].group);
    });
    // Tasks: the run of each module type, in pieces of at most kCellsPerTask cells. The
    // products read their operators where they are (SmallProduct.h), so a short piece costs
    // no more per cell than a long one, and short pieces balance the threads.
    constexpr std::size_t kCellsPerTask = 4;
    for (std::size_t a = 0; a < m_order.size();) {
        std::size_t b = a;
        while (b < m_order.size() && m_cells[m_order[b]].type == m_cells[m_order[a]].type)
            ++b;
        const std::size_t pieces = (b - a + kCellsPerTask - 1) / kCellsPerTask;
        for (std::size_t p = 0; p < pieces; ++p)
            m_tasks.emplace_back(a + (b - a) * p / pieces, a + (b - a) * (p + 1) / pieces);
        a = b;
    }

    // Per variant and channel: fold albedo, the indirect basis and Pin into S.
    cache.prepare(variants, log);
    for (const ModuleVariant& v : variants) {
        auto group = std::make_unique<Group>();
        const auto module = cache.get(v, log);
        const int type = static_cast<int>(v.type);
        const ProbeTypeOperators& t = ops.types[type];
        const ModuleMesh& moduleMesh = mesh.moduleMesh(v.type);
        group->type = v.type;
        group->open = openSidesAtRotation0(v.type);
        // The same k as MrtSolver: the request, clamped to what every channel's basis holds.
        group->k = mrt.k;
        for (int c = 0; c < module->channelCount(); ++c)
            group->k = std::min(group->k, module->basis(c, mrt.basis).kMax());
        group->fieldSize = interfaces->basisSize();
        group->grey = module->grey;
        const int k = group->k, f = group->fieldSize;
        group->directColumns = m_settings.direct == ProbeDirect::Basis ? k : 0;
        const int k0 = group->directColumns;
        for (int c = 0; c < 3; ++c) {
            Eigen::VectorXd rho(moduleMesh.vertices().size());
            for (Eigen::Index i = 0; i < rho.size(); ++i)
                rho(i) = v.materials[moduleMesh.vertices()[i].group][c];
            const Eigen::MatrixXd shFromIrradiance = t.shFromRadiosity * rho.asDiagonal();
            const ModuleBasis& basis = module->basis(c, mrt.basis);
            Eigen::MatrixXd state(t.shFromRadiosity.rows(), k0 + k + f * group->open.count());
            if (k0 > 0)
                state.leftCols(k0) = shFromIrradiance * basis.directFromCoeff.leftCols(k0);
            state.middleCols(k0, k) = shFromIrradiance * basis.indirectFromCoeff.leftCols(k);
            int column = k0 + k;
            for (Side side : kAllSides) {
                if (!group->open.has(side))
                    continue;
                const int e = static_cast<int>(side);
                state.middleCols(column, f) =
                    shFromIrradiance * interfaces->irradianceFromField[type][e] + t.shFromField[e];
                column += f;
            }
            Channel& ch = group->channels[c];
            ch.albedo = rho.cast<float>();
            ch.shFromState = state.cast<float>();
            if (mrt.reconstruct == Precision::BFloat16)
                ch.shFromStateBf16 = bf16::pack(ch.shFromState);
        }
        m_groups.push_back(std::move(group));
    }
    m_sh.assign(static_cast<std::size_t>(probeCount()) * kShCount * 3, 0.0f);
}

LightProbes::~LightProbes() = default;

void LightProbes::update(const MrtResult& result, const std::vector<Vec3>& direct) {
    const auto start = std::chrono::steady_clock::now();
    MRT_CHECK(result.coefficients.size() == m_cells.size() * 3,
              "%zu coefficient vectors for %zu cells", result.coefficients.size(),
              m_cells.size());
    MRT_CHECK(m_settings.direct != ProbeDirect::Basis ||
                  result.directCoefficients.size() == m_cells.size() * 3,
              "%zu direct coefficient vectors for %zu cells", result.directCoefficients.size(),
              m_cells.size());
    MRT_CHECK(result.incomingFields.empty() || result.incomingFields.size() == m_cells.size() * 12,
              "%zu incoming fields for %zu cells", result.incomingFields.size(), m_cells.size());
    parallelFor(m_tasks.size(), 1, [&](std::size_t begin, std::size_t end) {
        for (std::size_t task = begin; task < end; ++task)
            updateCells(m_tasks[task].first, m_tasks[task].second, result, direct);
    });
    m_lastUpdateMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();
}

void LightProbes::updateCells(std::size_t begin, std::size_t end, const MrtResult& result,
                              const std::vector<Vec3>& direct) {
    const bool fields = !result.incomingFields.empty();
    const int rows = m_perCell * kShCount;
    using Strided = Eigen::Map<Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
    // Scratch per thread, kept from update to update (a cell's SH block alone is 27 KB at
    // grid 4).
    thread_local Eigen::MatrixXf lit, litSh, sh, states, world;
    thread_local std::vector<Eigen::Index> litCells;
    world.resize(kShCount, 3 * m_perCell);
    for (std::size_t runBegin = begin; runBegin < end;) {
        const int type = m_cells[m_order[runBegin]].type;
        std::size_t runEnd = runBegin;
        while (runEnd < end && m_cells[m_order[runEnd]].type == type)
            ++runEnd;
        const TypeOps& t = *m_types[type];
        const Eigen::Index cells = static_cast<Eigen::Index>(runEnd - runBegin);
        // What the surfaces reflect of their direct light, from every vertex (Exact) or,
        // with ProbeDirect::Basis, through the basis in the state product below.
        if (m_settings.direct == ProbeDirect::Basis) {
            sh.setZero(rows, 3 * cells);
        } else {
            // rho . e_d: column 3 j + channel is cell j's channel. Only cells with direct
            // light are multiplied (most cells of a maze have none, and their columns would be
            // exactly zero).
            lit.resize(t.vertices, 3 * cells);
            litCells.clear();
            for (Eigen::Index j = 0; j < cells; ++j) {
                const CellInfo& info = m_cells[m_order[runBegin + j]];
                const Group& g = *m_groups[info.group];
                MRT_CHECK(info.firstVertex + t.vertices <= static_cast<int>(direct.size()),
                          "%zu direct values", direct.size());
                const Vec3* e = direct.data() + info.firstVertex;
                const float *r0 = g.channels[0].albedo.data(), *r1 = g.channels[1].albedo.data(),
                            *r2 = g.channels[2].albedo.data();
                const Eigen::Index slot = static_cast<Eigen::Index>(litCells.size());
                float *c0 = lit.col(3 * slot).data(), *c1 = c0 + t.vertices, *c2 = c1 + t.vertices;
                bool any = false;
                for (int i = 0; i < t.vertices; ++i) {
                    c0[i] = r0[i] * static_cast<float>(e[i].x);
                    c1[i] = r1[i] * static_cast<float>(e[i].y);
                    c2[i] = r2[i] * static_cast<float>(e[i].z);
                    any = any || c0[i] != 0 || c1[i] != 0 || c2[i] != 0;
                }
                if (any)
                    litCells.push_back(j);
            }
            const Eigen::Index litCount = static_cast<Eigen::Index>(litCells.size());
            if (litCount == cells) {
                sh.resize(rows, 3 * cells);
                small_product::setProduct(t.shFromRadiosity, lit, sh);
            } else {
                sh.setZero(rows, 3 * cells);
                if (litCount > 0) {
                    litSh.resize(rows, 3 * litCount);
                    small_product::setProduct(t.shFromRadiosity, lit.leftCols(3 * litCount), litSh);
                    for (Eigen::Index i = 0; i < litCount; ++i)
                        sh.middleCols(3 * litCells[i], 3) = litSh.middleCols(3 * i, 3);
                }
            }
        }

        // The module's indirect light (basis coefficients) and the light entering through its
        // openings (landing on its surfaces, and seen directly): the cells' states
        // [(w0;) w; c_E...] times the variant's operator, one product per variant (per
        // channel unless grey).
        for (Eigen::Index a = 0; a < cells;) {
            const Group& g = *m_groups[m_cells[m_order[runBegin + a]].group];
            Eigen::Index b = a;
            while (b < cells && m_cells[m_order[runBegin + b]].group == m_cells[m_order[runBegin + a]].group)
                ++b;
            const Eigen::Index m = g.channels[0].shFromState.cols();
            states.setZero(m, 3 * (b - a));
            const int k0 = g.directColumns;
            for (Eigen::Index j = a; j < b; ++j) {
                const int cell = m_order[runBegin + j];
                for (int c = 0; c < 3; ++c) {
                    auto x = states.col(3 * (j - a) + c);
                    const Eigen::VectorXf& w = result.coefficients[cell * 3 + c];
                    MRT_CHECK(w.size() == g.k, "cell %d has %ld coefficients, expected %d", cell,
                              static_cast<long>(w.size()), g.k);
                    if (k0 > 0) {
                        const Eigen::VectorXf& w0 = result.directCoefficients[cell * 3 + c];
                        MRT_CHECK(w0.size() == k0, "cell %d has %ld direct coefficients, expected %d",
                                  cell, static_cast<long>(w0.size()), k0);
                        x.head(k0) = w0;
                    }
                    x.segment(k0, g.k) = w;
                    if (!fields)
                        continue;
                    int column = k0 + g.k;
                    for (int side = 0; side < 4; ++side) {
                        if (!g.open.has(static_cast<Side>(side)))
                            continue;
                        const Eigen::VectorXf& in =
                            result.incomingFields[(cell * 3 + c) * 4 + side];
                        if (in.size()) {
                            MRT_CHECK(in.size() == g.fieldSize, "field of %ld, expected %d",
                                      static_cast<long>(in.size()), g.fieldSize);
                            x.segment(column, g.fieldSize) = in;
                        }
                        column += g.fieldSize;
                    }
                }
            }
            // out += the channel's operator times its cells' states, in the precision of the
            // relight's reconstruction.
            auto addStateProduct = [&](const Channel& ch, const auto& in, auto&& out) {
                if (ch.shFromStateBf16.empty())
                    small_product::addProduct(ch.shFromState, in, out);
                else
                    bf16::addProduct(ch.shFromStateBf16, in, out);
            };
            if (g.grey) {
                addStateProduct(g.channels[0], states, sh.middleCols(3 * a, 3 * (b - a)));
            } else {
                for (int c = 0; c < 3; ++c) {
                    Strided out(sh.col(3 * a + c).data(), sh.rows(), b - a,
                                Eigen::OuterStride<>(3 * sh.rows()));
                    const Strided in(states.col(c).data(), m, b - a, Eigen::OuterStride<>(3 * m));
                    addStateProduct(g.channels[c], in, out);
                }
            }
            a = b;
        }

        // To the world frame: every probe's SH rotated (a 9-row view of the cell's block:
        // column channel * probes + slot), then put in its world lattice slot, stored
        // [slot][coefficient][channel].
        for (Eigen::Index j = 0; j < cells; ++j) {
            const int cell = m_order[runBegin + j];
            const CellInfo& info = m_cells[cell];
            const Eigen::Map<const Eigen::Matrix<float, kShCount, Eigen::Dynamic>> local(
                sh.col(3 * j).data(), kShCount, 3 * m_perCell);
            // Eigen's product of a fixed 9 x 9 with these 192 columns went through its general
            // kernel and packed them first: 30 % of an update through the basis (perf).
            small_product::setProduct(m_rotateSh[info.rotation], local, world);
            const std::vector<int>& worldSlot = m_worldSlot[info.rotation];
            float* out = m_sh.data() + static_cast<std::size_t>(cell) * rows * 3;
            for (int slot = 0; slot < m_perCell; ++slot) {
                float* o = out + static_cast<std::size_t>(worldSlot[slot]) * kShCount * 3;
                const float *w0 = &world(0, slot), *w1 = &world(0, m_perCell + slot),
                            *w2 = &world(0, 2 * m_perCell + slot);
                for (int i = 0; i < kShCount; ++i) {
                    o[i * 3] = w0[i];
                    o[i * 3 + 1] = w1[i];
                    o[i * 3 + 2] = w2[i];
                }
            }
        }
        runBegin = runEnd;
    }
}

Vec3 LightProbes::probePosition(int probe) const {
    const int cell = probe / m_perCell, slot = probe % m_perCell;
    const int ix = slot % m_grid, iz = (slot / m_grid) % m_grid, iy = slot / (m_grid * m_grid);
    return Vec3{m_levelGrid.cellX(cell) + m_settings.coordinate(ix), m_settings.coordinate(iy),
                m_levelGrid.cellZ(cell) + m_settings.coordinate(iz)} *
           m_cellSize;
}

Sh9Rgb LightProbes::sh(int probe) const {
    Sh9Rgb out;
    const float* p = m_sh.data() + static_cast<std::size_t>(probe) * kShCount * 3;
    for (int i = 0; i < kShCount; ++i)
        out[i] = {p[i * 3], p[i * 3 + 1], p[i * 3 + 2]};
    return out;
}

bool LightProbes::connected(int cell, Side side) const {
    const int other = m_levelGrid.neighbour(cell, side);
    return other >= 0 && m_levelGrid.openSides(cell).has(side) &&
           m_levelGrid.openSides(other).has(oppositeSide(side));
}

LightProbes::AxisBlend LightProbes::axisBlend(double u, int cell, bool clampToCell) const {
    AxisBlend out;
    const double t = u - cell;
    const double first = m_settings.coordinate(0), last = m_settings.coordinate(m_grid - 1);
    if (clampToCell && (t <= first || t >= last)) {
        out.index[0] = out.index[1] = t <= first ? 0 : m_grid - 1;
    } else if (t < first) {
        // Between the last layer of the cell before and this cell's first.
        out = {{-1, 0}, {m_grid - 1, 0}, (t - (last - 1)) / (first - (last - 1))};
    } else if (t >= last) {
        out = {{0, 1}, {m_grid - 1, 0}, (t - last) / (1 + first - last)};
    } else {
        int i = 0;
        while (i + 2 < m_grid && t >= m_settings.coordinate(i + 1))
            ++i;
        out = {{0, 0}, {i, i + 1},
               (t - m_settings.coordinate(i)) /
                   (m_settings.coordinate(i + 1) - m_settings.coordinate(i))};
    }
    return out;
}

std::optional<ProbeBlend> LightProbes::blendAt(const Vec3& point) const {
    const double s = m_cellSize;
    const int cx = static_cast<int>(std::floor(point.x / s));
    const int cz = static_cast<int>(std::floor(point.z / s));
    const int cell = m_levelGrid.cellAt(cx, cz);
    if (cell < 0)
        return std::nullopt;
    // Per axis the two lattice corners around the point; vertically within the cell.
    const AxisBlend bx = axisBlend(point.x / s, cx, false), bz = axisBlend(point.z / s, cz, false);
    const AxisBlend by = axisBlend(std::clamp(point.y / s, 0.0, 1.0), 0, true);

    const Side sideX[2] = {Side::West, Side::East}, sideZ[2] = {Side::North, Side::South};
    ProbeBlend blend;
    double total = 0;
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
            const double wxz = (a ? bx.t : 1 - bx.t) * (b ? bz.t : 1 - bz.t);
            const int dx = bx.offset[a], dz = bz.offset[b];
            // May the point's cell see this corner's cell? Itself; a neighbour it opens onto;
            // a diagonal one by one of the two L-shaped paths.
            bool valid = true;
            if (dx != 0 && dz != 0) {
                const Side sx = sideX[dx > 0], sz = sideZ[dz > 0];
                const int nx = m_levelGrid.neighbour(cell, sx), nz = m_levelGrid.neighbour(cell, sz);
                valid = (connected(cell, sx) && connected(nx, sz)) ||
                        (connected(cell, sz) && connected(nz, sx));
            } else if (dx != 0) {
                valid = connected(cell, sideX[dx > 0]);
            } else if (dz != 0) {
                valid = connected(cell, sideZ[dz > 0]);
            }
            if (!valid || wxz <= 0)
                continue;
            const int corner = m_levelGrid.cellAt(cx + dx, cz + dz);
            for (int c = 0; c < 2; ++c) {
                const double wy = c ? by.t : 1 - by.t;
                if (wy <= 0)
                    continue;
                blend.probes[blend.count] =
                    corner * m_perCell + probeSlot(bx.index[a], by.index[c], bz.index[b], m_grid);
                blend.weights[blend.count] = static_cast<float>(wxz * wy);
                ++blend.count;
            }
            total += wxz;
        }
    MRT_CHECK(total > 0, "no probe around (%g, %g, %g)", point.x, point.y, point.z);
    for (int i = 0; i < blend.count; ++i)
        blend.weights[i] = static_cast<float>(blend.weights[i] / total);
    return blend;
}

std::optional<Sh9Rgb> LightProbes::shAt(const Vec3& point) const {
    const std::optional<ProbeBlend> blend = blendAt(point);
    if (!blend)
        return std::nullopt;
    Sh9Rgb out{};
    for (int i = 0; i < blend->count; ++i) {
        const float* p = m_sh.data() + static_cast<std::size_t>(blend->probes[i]) * kShCount * 3;
        for (int j = 0; j < kShCount; ++j)
            out[j] += Vec3{p[j * 3], p[j * 3 + 1], p[j * 3 + 2]} * blend->weights[i];
    }
    return out;
}

std::optional<Vec3> LightProbes::irradiance(const Vec3& point, const Vec3& normal) const {
    const std::optional<Sh9Rgb> sh = shAt(point);
    if (!sh)
        return std::nullopt;
    const Vec3 e = shIrradiance(*sh, normalize(normal));
    return Vec3{std::max(e.x, 0.0), std::max(e.y, 0.0), std::max(e.z, 0.0)};
}

Result<std::shared_ptr<const LightProbes>> lightLevelProbes(const Level& level,
                                                            const RelightSettings& settings,
                                                            const ProbeSettings& probes) {
    if (level.cells.empty())
        return Error{"the level has no cells"};
    const Result<MrtSettings> mrt = mrtSettingsOf(settings);
    if (!mrt)
        return Error{mrt.error()};
    const Result<ProbeSettings> fromSettings = probeSettingsOf(settings);
    if (!fromSettings)
        return Error{fromSettings.error()};
    ProbeSettings withDirect = probes;
    withDirect.direct = fromSettings->direct;
    const int resolution = settings.resolution > 0 ? settings.resolution : kDefaultResolution;
    PrecomputeSettings precompute;
    precompute.resolution = resolution;
    precompute.cellSize = level.cellSize;
    ModuleCache cache(settings.cacheDir.empty() ? defaultCacheDirectory() : settings.cacheDir,
                      precompute);
    const LevelMesh mesh(level, resolution);
    const RayScene scene(mesh);
    const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
    const MrtSolver solver(level, mesh, cache, *mrt);
    auto out = std::make_shared<LightProbes>(level, mesh, cache, *mrt, withDirect);
    out->update(solver.relight(direct), direct);
    return std::shared_ptr<const LightProbes>(std::move(out));
}

} // namespace mrt
