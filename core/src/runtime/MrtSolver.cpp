#include "mrt/runtime/MrtSolver.h"

#include "mrt/util/Check.h"

#include <chrono>
#include <limits>
#include <map>

namespace mrt {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

/// The local side of a module placed with `rotation` that faces world side `world`.
int localSide(Side world, int rotation) {
    return static_cast<int>(rotateSide(world, (360 - rotation) % 360));
}

} // namespace

MrtSolver::MrtSolver(const Level& level, const LevelMesh& mesh, ModuleCache& cache,
                     const MrtSettings& settings, const CacheLog& log)
    : m_mesh(mesh), m_settings(settings), m_usedK(settings.k) {
    MRT_CHECK(settings.k >= 1 && settings.depth >= 0 && settings.depth <= kMaxMrtDepth,
              "k = %d, depth = %d", settings.k, settings.depth);
    MRT_CHECK(mesh.resolution() == cache.settings().resolution,
              "mesh resolution %d, cache resolution %d", mesh.resolution(),
              cache.settings().resolution);
    // Group cells by variant, then fetch (or precompute) every variant at once.
    std::vector<ModuleVariant> variants;
    m_cells.resize(level.cells.size());
    for (std::size_t c = 0; c < level.cells.size(); ++c) {
        const ModuleVariant v = moduleVariantOf(level, static_cast<int>(c));
        std::size_t g = 0;
        while (g < variants.size() && !(variants[g] == v))
            ++g;
        if (g == variants.size())
            variants.push_back(v);
        m_cells[c] = {static_cast<int>(g), level.cells[c].rotation};
    }
    cache.prepare(variants, log);
    m_interfaces = cache.interfaces(log);
    const InterfaceOperators& io = *m_interfaces;
    m_fieldSize = io.basisSize();

    // Compose each variant's operators per channel and side, in double, then store float.
    m_groups.resize(variants.size());
    m_usedK = variants.empty() ? settings.k : std::numeric_limits<int>::max();
    for (std::size_t g = 0; g < variants.size(); ++g) {
        Group& group = m_groups[g];
        group.module = cache.get(variants[g], log);
        const int type = static_cast<int>(variants[g].type);
        group.open = openSidesAtRotation0(variants[g].type);
        group.k = std::min(settings.k, group.module->basis(0, settings.basis).kMax());
        for (int c = 0; c < group.module->channelCount(); ++c)
            group.k = std::min(group.k, group.module->basis(c, settings.basis).kMax());
        m_usedK = std::min(m_usedK, group.k);
        for (Side side : kAllSides)
            if (group.open.has(side))
                group.irradianceFromField[static_cast<int>(side)] =
                    io.irradianceFromField[type][static_cast<int>(side)].cast<float>();
        const ModuleMesh& moduleMesh = mesh.moduleMesh(variants[g].type);
        for (int c = 0; c < group.module->channelCount(); ++c) {
            const ModuleBasis& b = group.module->basis(c, settings.basis);
            const Eigen::MatrixXd p = b.projectionForRank(group.k);
            const Eigen::MatrixXd r = b.indirectFromCoeff.leftCols(group.k);
            Eigen::VectorXd rho(moduleMesh.vertices().size());
            for (Eigen::Index i = 0; i < rho.size(); ++i)
                rho(i) = variants[g].materials[moduleMesh.vertices()[i].group][c];
            Channel& ch = group.channels[c];
            ch.coeffFromDirect = p.cast<float>();
            ch.indirectFromCoeff = r.cast<float>();
            for (Side x : kAllSides) {
                if (!group.open.has(x))
                    continue;
                const int xi = static_cast<int>(x);
                const Eigen::MatrixXd q = io.fieldFromRadiosity[type][xi] * rho.asDiagonal();
                ch.fieldFromDirect[xi] = q.cast<float>();
                ch.fieldFromCoeff[xi] = (q * r).cast<float>();
                for (Side e : kAllSides)
                    if (group.open.has(e))
                        ch.fieldFromField[static_cast<int>(e)][xi] =
                            (q * io.irradianceFromField[type][static_cast<int>(e)]).cast<float>();
            }
            for (Side e : kAllSides)
                if (group.open.has(e))
                    ch.coeffFromField[static_cast<int>(e)] =
                        (p * io.irradianceFromField[type][static_cast<int>(e)]).cast<float>();
        }
    }

    // Links: light leaving a cell through an open side reaches the neighbour if the facing
    // side is open too (depth 1), and at depth d also crosses up to d - 1 cells without
    // touching them, to the cell beyond each of their other open sides. A link's operator is
    // the product of the through matrices of its turns, composed once per turn sequence.
    const LevelGrid& grid = mesh.grid();
    std::map<std::vector<int>, int> composedIndex;
    for (int a = 0; a < static_cast<int>(m_cells.size()); ++a)
        for (Side x : kAllSides) {
            if (!grid.openSides(a).has(x))
                continue;
            // Walk outwards: (cell entered, side entered through, turns so far).
            struct Step {
                int cell;
                Side entry;
                std::vector<int> turns;
            };
            std::vector<Step> frontier;
            const int b = grid.neighbour(a, x);
            if (b >= 0 && grid.openSides(b).has(oppositeSide(x)))
                frontier.push_back({b, oppositeSide(x), {}});
            for (int hop = 1; hop <= settings.depth && !frontier.empty(); ++hop) {
                std::vector<Step> next;
                for (const Step& step : frontier) {
                    Link link{a, localSide(x, m_cells[a].rotation), step.cell,
                              localSide(step.entry, m_cells[step.cell].rotation), -1};
                    if (!step.turns.empty()) {
                        auto [it, added] = composedIndex.emplace(
                            step.turns, static_cast<int>(m_composed.size()));
                        if (added) {
                            Eigen::MatrixXd m = Eigen::MatrixXd::Identity(m_fieldSize, m_fieldSize);
                            for (int t : step.turns)
                                m = io.through[t] * m;
                            m_composed.push_back(m.cast<float>());
                        }
                        link.turn = it->second;
                    }
                    (step.turns.empty() ? m_neighbourLinks : m_throughLinks).push_back(link);
                    if (hop == settings.depth)
                        continue;
                    for (Side y : kAllSides) {
                        if (y == step.entry || !grid.openSides(step.cell).has(y))
                            continue;
                        const int c = grid.neighbour(step.cell, y);
                        if (c < 0 || !grid.openSides(c).has(oppositeSide(y)))
                            continue;
                        Step onward{c, oppositeSide(y), step.turns};
                        onward.turns.push_back(static_cast<int>(*turnBetween(step.entry, y)));
                        next.push_back(std::move(onward));
                    }
                }
                frontier = std::move(next);
            }
        }
}

MrtResult MrtSolver::relight(const std::vector<Vec3>& direct) const {
    MRT_CHECK(direct.size() == m_mesh.vertices().size(), "%zu direct values for %zu vertices",
              direct.size(), m_mesh.vertices().size());
    MrtResult result;
    result.indirect.assign(direct.size(), Vec3{});
    const int cells = static_cast<int>(m_cells.size());
    const int f = m_fieldSize;
    using Vec = Eigen::VectorXf;

    // Per cell and channel: direct light, its coefficients w0, and the current w.
    auto start = std::chrono::steady_clock::now();
    std::vector<std::array<Vec, 3>> ed(cells), w0(cells), w(cells);
    std::vector<std::array<std::array<Vec, 4>, 3>> directField(cells);
    for (int cell = 0; cell < cells; ++cell) {
        const Group& g = m_groups[m_cells[cell].group];
        const int n = g.module->vertexCount;
        const int first = m_mesh.cellFirstVertex(cell);
        for (int c = 0; c < 3; ++c) {
            Vec& e = ed[cell][c];
            e.resize(n);
            for (int i = 0; i < n; ++i)
                e(i) = static_cast<float>(direct[first + i][c]);
            // Project direct light onto the basis.
            const Channel& ch = channel(g, c);
            w0[cell][c] = ch.coeffFromDirect * e;
            w[cell][c] = w0[cell][c];
            if (m_settings.depth > 0)
                for (Side x : kAllSides)
                    if (g.open.has(x))
                        directField[cell][c][static_cast<int>(x)] =
                            ch.fieldFromDirect[static_cast<int>(x)] * e;
        }
    }
    result.timings.project = msSince(start);

    // Bounce loop: fields leave every module, arrive in its neighbours (and two cells away),
    // and what lands there becomes their new direct light.
    start = std::chrono::steady_clock::now();
    std::vector<std::array<std::array<Vec, 4>, 3>> in(cells), out(cells);
    for (int cell = 0; cell < cells; ++cell)
        for (int c = 0; c < 3; ++c)
            for (int s = 0; s < 4; ++s)
                if (m_groups[m_cells[cell].group].open.has(static_cast<Side>(s))) {
                    in[cell][c][s] = Vec::Zero(f);
                    out[cell][c][s] = Vec::Zero(f);
                }
    if (m_settings.depth > 0) {
        for (int it = 1; it <= m_settings.maxIterations; ++it) {
            result.iterations = it;
            // Outgoing fields: direct radiosity exactly, indirect through the basis, and
            // injected light reflected once exactly.
            for (int cell = 0; cell < cells; ++cell) {
                const Group& g = m_groups[m_cells[cell].group];
                for (int c = 0; c < 3; ++c) {
                    const Channel& ch = channel(g, c);
                    for (int x = 0; x < 4; ++x) {
                        if (!g.open.has(static_cast<Side>(x)))
                            continue;
                        Vec& o = out[cell][c][x];
                        o = directField[cell][c][x] + ch.fieldFromCoeff[x] * w[cell][c];
                        for (int e = 0; e < 4; ++e)
                            if (g.open.has(static_cast<Side>(e)))
                                o.noalias() += ch.fieldFromField[e][x] * in[cell][c][e];
                    }
                }
            }
            // Carry them along the links into fresh incoming fields.
            double change2 = 0, norm2 = 0;
            std::vector<std::array<std::array<Vec, 4>, 3>> next(cells);
            for (int cell = 0; cell < cells; ++cell)
                for (int c = 0; c < 3; ++c)
                    for (int s = 0; s < 4; ++s)
                        if (in[cell][c][s].size())
                            next[cell][c][s] = Vec::Zero(f);
            for (const Link& l : m_neighbourLinks)
                for (int c = 0; c < 3; ++c)
                    next[l.to][c][l.toSide] += out[l.from][c][l.fromSide];
            for (const Link& l : m_throughLinks)
                for (int c = 0; c < 3; ++c)
                    next[l.to][c][l.toSide].noalias() +=
                        m_composed[l.turn] * out[l.from][c][l.fromSide];
            for (int cell = 0; cell < cells; ++cell)
                for (int c = 0; c < 3; ++c)
                    for (int s = 0; s < 4; ++s)
                        if (next[cell][c][s].size()) {
                            change2 += (next[cell][c][s] - in[cell][c][s]).squaredNorm();
                            norm2 += next[cell][c][s].squaredNorm();
                        }
            in.swap(next);
            // What lands in a module is new direct light for it.
            for (int cell = 0; cell < cells; ++cell) {
                const Group& g = m_groups[m_cells[cell].group];
                for (int c = 0; c < 3; ++c) {
                    const Channel& ch = channel(g, c);
                    w[cell][c] = w0[cell][c];
                    for (int e = 0; e < 4; ++e)
                        if (g.open.has(static_cast<Side>(e)))
                            w[cell][c].noalias() += ch.coeffFromField[e] * in[cell][c][e];
                }
            }
            if (change2 <= m_settings.tolerance * m_settings.tolerance * norm2)
                break;
            if (it == m_settings.maxIterations)
                result.converged = false;
        }
    }
    result.timings.propagate = msSince(start);

    // Reconstruct indirect light: the module's own bounces plus the light it received.
    start = std::chrono::steady_clock::now();
    for (int cell = 0; cell < cells; ++cell) {
        const Group& g = m_groups[m_cells[cell].group];
        const int first = m_mesh.cellFirstVertex(cell);
        for (int c = 0; c < 3; ++c) {
            Vec e = channel(g, c).indirectFromCoeff * w[cell][c];
            for (int s = 0; s < 4; ++s)
                if (g.open.has(static_cast<Side>(s)) && m_settings.depth > 0)
                    e.noalias() += g.irradianceFromField[s] * in[cell][c][s];
            for (Eigen::Index i = 0; i < e.size(); ++i)
                result.indirect[first + i][c] = e(i);
        }
    }
    result.timings.reconstruct = msSince(start);
    result.coefficients.resize(static_cast<std::size_t>(cells) * 3);
    result.incomingFields.resize(static_cast<std::size_t>(cells) * 12);
    for (int cell = 0; cell < cells; ++cell)
        for (int c = 0; c < 3; ++c) {
            result.coefficients[cell * 3 + c] = std::move(w[cell][c]);
            if (m_settings.depth > 0)
                for (int s = 0; s < 4; ++s)
                    result.incomingFields[(cell * 3 + c) * 4 + s] = std::move(in[cell][c][s]);
        }
    return result;
}

} // namespace mrt
