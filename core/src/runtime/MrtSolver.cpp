#include "mrt/runtime/MrtSolver.h"

#include "runtime/ApplyLink.h"
#include "runtime/Bf16Product.h"
#include "runtime/SmallProduct.h"

#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <functional>
#include <limits>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <numeric>
#include <tuple>
#include <utility>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace mrt {

namespace {

/// How far ahead the bounce loop prefetches the fields a link reads.
constexpr std::size_t kPrefetchLinks = 4;
/// The bounce loop's runs of cells within a slice (see relight()).
constexpr int kLoopRun = 8;
/// The bounce loop's tail is estimated only while the change shrinks by at least this
/// ratio per iteration: closer to 1 the estimate rho / (1 - rho) of what is left grows
/// without bound (relight() says more). A sealed room of albedo 0.99 contracts by 0.95.
constexpr double kTailMaxRatio = 0.99;

double msSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

/// The local side of a module placed with `rotation` that faces world side `world`.
int localSide(Side world, int rotation) {
    return static_cast<int>(rotateSide(world, (360 - rotation) % 360));
}

} // namespace

const char* precisionName(Precision precision) {
    return precision == Precision::BFloat16 ? "bf16" : "fp32";
}

std::optional<Precision> precisionFromName(const std::string& name) {
    if (name == "fp32")
        return Precision::Float32;
    if (name == "bf16")
        return Precision::BFloat16;
    return std::nullopt;
}

MrtSolver::MrtSolver(const Level& level, const LevelMesh& mesh, ModuleCache& cache,
                     const MrtSettings& settings, const CacheLog& log, LinkCache* linkCache)
    : m_mesh(mesh), m_settings(settings), m_usedK(settings.k) {
    MRT_CHECK(settings.k >= 1 && settings.depth >= 0 && settings.depth <= kMaxMrtDepth,
              "k = %d, depth = %d", settings.k, settings.depth);
    MRT_CHECK(mesh.resolution() == cache.settings().resolution,
              "mesh resolution %d, cache resolution %d", mesh.resolution(),
              cache.settings().resolution);
    // Group cells by variant, then fetch (or precompute) every variant at once.
    const LevelVariants grouped = levelVariants(level);
    const std::vector<ModuleVariant>& variants = grouped.variants;
    m_cellSlot.resize(level.cells.size());
    for (std::size_t c = 0; c < level.cells.size(); ++c)
        m_cellSlot[c].first = grouped.ofCell[c];
    cache.prepare(variants, log);
    m_interfaces = cache.interfaces(log);
    const InterfaceOperators& io = *m_interfaces;
    const int f = m_fieldSize = io.basisSize();

    // Compose each variant's operators per channel in double, then store them in float.
    // Each group lists its cells row by row (z, then x), so that a run of a group's cells is
    // one stretch of the level: the threads' parts (below) are stretches, not scattered cells.
    m_groups.resize(variants.size());
    std::vector<int> rowOrder(level.cells.size());
    std::iota(rowOrder.begin(), rowOrder.end(), 0);
    std::stable_sort(rowOrder.begin(), rowOrder.end(), [&](int a, int b) {
        const Cell &ca = level.cells[a], &cb = level.cells[b];
        return std::tie(ca.z, ca.x) < std::tie(cb.z, cb.x);
    });
    for (int c : rowOrder) {
        Group& g = m_groups[m_cellSlot[c].first];
        m_cellSlot[c].second = static_cast<int>(g.cells.size());
        g.cells.push_back(c);
    }
    m_usedK = variants.empty() ? settings.k : std::numeric_limits<int>::max();
    for (std::size_t gi = 0; gi < variants.size(); ++gi) {
        Group& group = m_groups[gi];
        group.module = cache.get(variants[gi], log);
        const int type = static_cast<int>(variants[gi].type);
        const SideSet open = openSidesAtRotation0(variants[gi].type);
        std::vector<int> sides;
        for (Side s : kAllSides)
            if (open.has(s)) {
                group.slot[static_cast<int>(s)] = static_cast<int>(sides.size());
                sides.push_back(static_cast<int>(s));
            }
        const int S = group.openCount = static_cast<int>(sides.size());
        group.channelOps = group.module->channelCount();
        group.vertices = group.module->vertexCount;
        group.k = settings.k;
        for (int c = 0; c < group.channelOps; ++c)
            group.k = std::min(group.k, group.module->basis(c, settings.basis).kMax());
        m_usedK = std::min(m_usedK, group.k);
        const int k = group.k, n = group.vertices, x = k + f * S;

        // Composed before, for an earlier layout with this variant: the same operators.
        // carryMode: 0 no carry, 1 a carry operator of its own, 2 the carry folded into the
        // exchange (depth 1: see VariantOperators::carry).
        const bool carries = settings.carry && settings.depth > 0 && S > 1;
        const bool foldCarry = carries && settings.depth == 1;
        const int carryMode = !carries ? 0 : foldCarry ? 2 : 1;
        const auto operatorsKey = std::make_tuple(static_cast<const void*>(group.module.get()),
                                                  static_cast<const void*>(m_interfaces.get()), k,
                                                  static_cast<int>(settings.basis), carryMode,
                                                  static_cast<int>(settings.reconstruct),
                                                  static_cast<int>(settings.project));
        if (linkCache)
            if (auto it = linkCache->byVariant.find(operatorsKey);
                it != linkCache->byVariant.end()) {
                group.ops = it->second.operators;
                ++linkCache->variantsReused;
                continue;
            }
        auto ops = std::make_shared<VariantOperators>();
        const ModuleMesh& moduleMesh = mesh.moduleMesh(variants[gi].type);
        // Carry: what entered through E and crosses untouched leaves through every other open
        // side Y. Rotation keeps turns, so the local sides give the world turn.
        Eigen::MatrixXd carry;
        if (carries) {
            carry = Eigen::MatrixXd::Zero(f * S, f * S);
            for (int y = 0; y < S; ++y)
                for (int e = 0; e < S; ++e)
                    if (e != y)
                        carry.block(y * f, e * f, f, f) =
                            io.through[static_cast<int>(*turnBetween(
                                static_cast<Side>(sides[e]), static_cast<Side>(sides[y])))];
            if (!foldCarry)
                ops->carry = carry.cast<float>();
        }
        for (int c = 0; c < group.channelOps; ++c) {
            const ModuleBasis& b = group.module->basis(c, settings.basis);
            const Eigen::MatrixXd p = b.projectionForRank(k);
            const Eigen::MatrixXd r = b.indirectFromCoeff.leftCols(k);
            Eigen::VectorXd rho(n);
            for (int i = 0; i < n; ++i)
                rho(i) = variants[gi].materials[moduleMesh.vertices()[i].group][c];
            // The bounce loop's operators, with what every iteration would redo folded in:
            // a cell sends G w + K c (w its coefficients, c its incoming fields), and its
            // coefficients are w = w0 + J c, so it sends G w0 + (K + G J) c. The first term,
            // fixed by the direct light, joins the projection; the loop runs on the rest.
            Eigen::MatrixXd project(x, n), sendW(f * S, k), exchange(f * S, f * S),
                receive(k, f * S), reconstruct(n, x);
            project.topRows(k) = p;
            reconstruct.leftCols(k) = r;
            for (int a = 0; a < S; ++a) {
                // Pout_X rho: the field a radiosity sends through side X.
                const Eigen::MatrixXd q = io.fieldFromRadiosity[type][sides[a]] * rho.asDiagonal();
                const Eigen::MatrixXd& pin = io.irradianceFromField[type][sides[a]];
                project.middleRows(k + a * f, f) = q;
                reconstruct.middleCols(k + a * f, f) = pin;
                receive.middleCols(a * f, f) = p * pin;
                // Outgoing through X: the indirect light's radiosity (via the basis) ...
                if (k > 0) // (a black module has no basis: sendW has no storage)
                    sendW.middleRows(a * f, f) = q * r;
                // ... and the light injected through each side E, reflected once exactly.
                for (int e = 0; e < S; ++e)
                    exchange.block(a * f, e * f, f, f) =
                        q * io.irradianceFromField[type][sides[e]];
            }
            if (k > 0) {
                project.bottomRows(f * S) += sendW * p;
                exchange += sendW * receive;
            }
            if (foldCarry)
                exchange += carry;
            Channel& ch = ops->channels[c];
            ch.project = paddedRows(project);
            ch.exchange = exchange.cast<float>();
            ch.receive = paddedRows(receive);
            ch.reconstruct = paddedRows(reconstruct); // its products write the padded rows too
            if (settings.reconstruct == Precision::BFloat16) // without exchange: R
                ch.reconstructBf16 = bf16::pack(settings.depth > 0
                                                    ? ch.reconstruct
                                                    : Eigen::MatrixXf(ch.reconstruct.leftCols(k)));
            if (settings.project == Precision::BFloat16) // without exchange: P
                ch.projectBf16 = bf16::pack(ch.project.topRows(settings.depth > 0 ? x : k));
        }
        group.ops = ops;
        if (linkCache) {
            linkCache->byVariant[operatorsKey] = {group.module, m_interfaces, group.ops};
            ++linkCache->variantsComposed;
        }
    }

    // Links: light leaving a cell through an open side reaches the neighbour if the facing
    // side is open too (depth 1), and at depth d also crosses up to d - 1 cells without
    // touching them, to the cell beyond each of their other open sides. A link's operator is
    // the product of the through matrices of its turns, composed once per turn sequence.
    const LevelGrid& grid = mesh.grid();
    // Turn sequences (at most kMaxMrtDepth - 1 turns of 3 kinds) as base-4 numbers with a
    // leading 1: a flat index.
    std::vector<int> composedIndex(1u << (2 * kMaxMrtDepth), -1);
    auto composed = [&](const std::vector<int>& turns) {
        std::size_t code = 1;
        for (int t : turns)
            code = 4 * code + static_cast<std::size_t>(t);
        MRT_CHECK(code < composedIndex.size(), "%zu turns", turns.size());
        int& index = composedIndex[code];
        if (index < 0) {
            Eigen::MatrixXd m = Eigen::MatrixXd::Identity(f, f);
            for (int t : turns)
                m = io.through[t] * m;
            index = static_cast<int>(m_composed.size());
            m_composed.push_back(m.cast<float>());
        }
        return index;
    };
    auto makeLink = [&](int from, Side fromWorld, int to, Side toWorld) {
        const auto [fg, fj] = m_cellSlot[from];
        const auto [tg, tj] = m_cellSlot[to];
        Link link;
        link.fromGroup = fg;
        link.fromCell = fj;
        link.toGroup = tg;
        link.toCell = tj;
        link.fromSlot = m_groups[fg].slot[localSide(fromWorld, level.cells[from].rotation)];
        link.toSlot = m_groups[tg].slot[localSide(toWorld, level.cells[to].rotation)];
        const int sentRows = f * m_groups[fg].openCount;
        link.fromOffset = fj * sentRows + link.fromSlot * f;
        link.fromChannelStride = static_cast<int>(m_groups[fg].cells.size()) * sentRows;
        MRT_CHECK(link.fromSlot >= 0 && link.toSlot >= 0, "link through a wall (%d -> %d)", from,
                  to);
        return link;
    };
    LinkCache localCache;
    LinkCache& patterns = linkCache ? *linkCache : localCache;
    for (int a = 0; a < static_cast<int>(level.cells.size()); ++a) {
        const Cell& source = level.cells[a];
        // The links of a cell depend only on the open sides of the cells within `depth` steps:
        // that neighbourhood is the key; an edit recomposes only the cells it changes.
        std::string key(1, static_cast<char>(settings.depth));
        for (int dz = -settings.depth; dz <= settings.depth; ++dz)
            for (int dx = -settings.depth; dx <= settings.depth; ++dx) {
                if (std::abs(dx) + std::abs(dz) > settings.depth)
                    continue;
                const int c = grid.cellAt(source.x + dx, source.z + dz);
                key.push_back(static_cast<char>(c < 0 ? 0xff : grid.openSides(c).bits));
            }
        auto found = patterns.byNeighbourhood.find(key);
        if (found == patterns.byNeighbourhood.end()) {
            found = patterns.byNeighbourhood.emplace(key, walkLinks(grid, a, settings.depth)).first;
            ++patterns.recomposed;
        } else {
            ++patterns.reused;
        }
        for (const WorldLink& w : found->second) {
            const int to = grid.cellAt(source.x + w.dx, source.z + w.dz);
            MRT_CHECK(to >= 0, "link to a missing cell (%d, %d)", source.x + w.dx, source.z + w.dz);
            Link link = makeLink(a, w.fromSide, to, w.toSide);
            link.last = static_cast<int>(w.turns.size()) == settings.depth - 1;
            if (w.turns.empty()) {
                ++m_neighbourCount;
            } else {
                link.through = composed(w.turns);
            }
            m_links.push_back(link);
        }
    }
    // Sort by destination (group, cell, side), keeping the walk's order among links that
    // share one (it fixes the order of the sums): a counting sort, linear in the links.
    {
        std::vector<std::size_t> base(m_groups.size() + 1, 0);
        for (std::size_t g = 0; g < m_groups.size(); ++g)
            base[g + 1] = base[g] + 4 * m_groups[g].cells.size();
        auto destination = [&](const Link& l) {
            return base[static_cast<std::size_t>(l.toGroup)] +
                   4 * static_cast<std::size_t>(l.toCell) + static_cast<std::size_t>(l.toSlot);
        };
        std::vector<std::size_t> start(base.back() + 1, 0);
        for (const Link& l : m_links)
            ++start[destination(l) + 1];
        for (std::size_t i = 1; i < start.size(); ++i)
            start[i] += start[i - 1];
        std::vector<Link> sorted(m_links.size());
        for (const Link& l : m_links)
            sorted[start[destination(l)]++] = l;
        m_links = std::move(sorted);
        // Where the links into each cell start (they are sorted by destination cell).
        m_groupBase.assign(m_groups.size() + 1, 0);
        for (std::size_t g = 0; g < m_groups.size(); ++g)
            m_groupBase[g + 1] = m_groupBase[g] + static_cast<int>(m_groups[g].cells.size());
        m_linksInto.assign(static_cast<std::size_t>(m_groupBase.back()) + 1, 0);
        for (const Link& l : m_links)
            ++m_linksInto[static_cast<std::size_t>(m_groupBase[l.toGroup] + l.toCell) + 1];
        for (std::size_t i = 1; i < m_linksInto.size(); ++i)
            m_linksInto[i] += m_linksInto[i - 1];
    }
    planTasks(rowOrder);
}

void MrtSolver::planTasks(const std::vector<int>& rowOrder) {
    // The work of a cell in one bounce iteration, in multiply-adds per channel: its exchange
    // product and carry, and the links that end there (a through link is an f x f product).
    const int f = m_fieldSize;
    auto cost = [&](int cell) {
        const auto [gi, j] = m_cellSlot[static_cast<std::size_t>(cell)];
        const Group& g = m_groups[gi];
        const double fs = f * g.openCount;
        double c = fs * fs + static_cast<double>(g.ops->carry.size()) + g.k * fs;
        const std::size_t into = static_cast<std::size_t>(m_groupBase[gi] + j);
        for (std::size_t li = m_linksInto[into]; li < m_linksInto[into + 1]; ++li)
            c += m_links[li].through >= 0 ? f * f : f;
        return c;
    };
    // Parts: one stretch of rows per worker thread, of equal work. The threaded stages hand
    // each worker its own part first (parallelForParts), so the bounce loop reads fields that
    // its own core sent, and only the links across a part's border cross between the cores'
    // caches. Below kPartsFrom cells a level is one part, its slices handed out as they come:
    // its state fits one core's L2 either way, and parts only narrow its slices (cedec_scale's
    // 36 cells in 2 parts: relight 0.20 -> 0.26 ms with a serial loop, and no better threaded).
    const int parts = m_cellSlot.size() >= kPartsFrom ? std::max(1, workerThreadCount()) : 1;
    std::vector<int> partOf(m_cellSlot.size(), 0);
    double total = 0;
    for (int c : rowOrder)
        total += cost(c);
    double before = 0;
    for (int c : rowOrder) {
        const double w = cost(c);
        // A cell belongs to the part its middle falls in (every cell costs something: each
        // module has an open side; the test keeps a zero total from dividing).
        if (total > 0)
            partOf[static_cast<std::size_t>(c)] =
                std::min(parts - 1, static_cast<int>((before + 0.5 * w) / total * parts));
        before += w;
    }
    // Slices of at most 48 cells of one group within one part, every channel: 48 columns
    // keep a product efficient; a part's run of a group is cut into equal slices. Within a
    // part the costliest slices go first, so what is left to share at the end is small.
    constexpr int kSlice = 48;
    m_partBegin.assign(1, 0);
    for (int p = 0; p < parts; ++p) {
        std::vector<std::pair<double, CellTask>> slices;
        for (int gi = 0; gi < static_cast<int>(m_groups.size()); ++gi) {
            const std::vector<int>& cells = m_groups[gi].cells;
            const int m = static_cast<int>(cells.size());
            // The group's cells are in row order, so part p's are one run of them.
            int b = 0;
            while (b < m && partOf[static_cast<std::size_t>(cells[b])] < p)
                ++b;
            int e = b;
            while (e < m && partOf[static_cast<std::size_t>(cells[e])] == p)
                ++e;
            const int n = e - b, pieces = (n + kSlice - 1) / kSlice;
            for (int i = 0; i < pieces; ++i) {
                const int first = b + n * i / pieces, last = b + n * (i + 1) / pieces;
                double c = 0;
                for (int j = first; j < last; ++j)
                    c += cost(cells[j]);
                slices.push_back({c, CellTask{gi, first, last - first}});
            }
        }
        std::stable_sort(slices.begin(), slices.end(),
                         [](const auto& a, const auto& b) { return a.first > b.first; });
        for (const auto& s : slices)
            m_cellTasks.push_back(s.second);
        m_partBegin.push_back(m_cellTasks.size());
    }
}

std::vector<MrtSolver::WorldLink> MrtSolver::walkLinks(const LevelGrid& grid, int a, int depth) {
    std::vector<WorldLink> links;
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
        for (int hop = 1; hop <= depth && !frontier.empty(); ++hop) {
            std::vector<Step> next;
            for (const Step& step : frontier) {
                links.push_back({grid.cellX(step.cell) - grid.cellX(a),
                                 grid.cellZ(step.cell) - grid.cellZ(a), x, step.entry, step.turns});
                if (hop == depth)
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
    return links;
}

MrtSolver::Work MrtSolver::work(int iterations) const {
    Work w;
    const double f = m_fieldSize;
    const bool exchange = m_settings.depth > 0;
    for (const Group& g : m_groups) {
        const double m = static_cast<double>(g.cells.size()), n = g.vertices, k = g.k;
        const double fs = f * g.openCount, x = exchange ? k + fs : k;
        const double cols = 3 * m; // every channel is a column, grey or not
        w.project += 2 * x * n * cols;
        w.reconstruct += 2 * n * x * cols;
        if (exchange) // X c every iteration, w = w0 + J c once at the end
            w.propagate += iterations * 2 * fs * fs * cols + 2 * k * fs * cols;
        const double carried = static_cast<double>(g.ops->carry.size());
        w.propagate += iterations * 2 * carried * cols;
        // Operators read once per use; vertex data: double in, float copy, float out, double out.
        const double ops = g.channelOps * (x * n + n * x + (exchange ? fs * fs + k * fs : 0));
        w.operatorBytes += 4 * (ops + carried);
        w.bytes += 4 * g.channelOps * (x * n + n * x) +
                   (exchange ? iterations * 4 * (g.channelOps * fs * fs + carried) +
                                   4 * g.channelOps * k * fs
                             : 0);
        w.bytes += n * cols * (8 + 4 + 4 + 8);
    }
    for (const Link& l : m_links)
        w.propagate += iterations * 3 * (l.through >= 0 ? 2 * f * f : f);
    return w;
}

bool MrtSolver::allGrey() const {
    for (const Group& g : m_groups)
        if (g.channelOps != 1)
            return false;
    return true;
}

MrtResult MrtSolver::relight(const std::vector<Vec3>& direct, bool singleChannel,
                             bool keepState, const std::vector<std::uint8_t>* litCells,
                             std::vector<Vec3> storage, WarmState* keep) const {
    MRT_CHECK(direct.size() == m_mesh.vertices().size(), "%zu direct values for %zu vertices",
              direct.size(), m_mesh.vertices().size());
    MRT_CHECK(!singleChannel || allGrey(), "a single channel needs grey albedo everywhere");
    const int channels = singleChannel ? 1 : 3;
    using Mat = Eigen::MatrixXf;
    MRT_CHECK(!litCells || litCells->size() == m_cellSlot.size(), "%zu lit flags for %zu cells",
              litCells ? litCells->size() : 0, m_cellSlot.size());
    MrtResult result;
    result.indirect = std::move(storage);
    result.indirect.resize(direct.size());
    const int f = m_fieldSize;
    const int groups = static_cast<int>(m_groups.size());
    const bool exchange = m_settings.depth > 0;
    // The stages run on the worker threads from kThreadFrom cells, where splitting pays for
    // the synchronisation; the bounce loop only from kPartsFrom, where each thread has a part
    // of the level of its own. Below that a level is one part whose slices go to whichever
    // thread is free, so every iteration reads fields the other core wrote (a cache line
    // passed between the cores costs 0.4-0.5 us here) and waits at a barrier. Measured
    // (mrt_kernels_bench, alternated twice): teaser's loop 0.049-0.053 ms threaded against
    // 0.026-0.036 serial, cedec_scale's at depth 1 0.088-0.090 against 0.061-0.063, at depth 2
    // 0.097-0.099 against 0.092-0.096.
    const bool threaded = m_cellSlot.size() >= kThreadFrom;
    const bool threadedLoop = m_cellSlot.size() >= kPartsFrom;
    // Every stage hands out the same tasks in the same parts (planTasks), so a core works on
    // the cells whose state it wrote in the stage before.
    auto forCellTasks = [&](const std::function<void(const CellTask&)>& body) {
        if (threaded) {
            parallelForParts(m_partBegin, [&](std::size_t t) { body(m_cellTasks[t]); });
        } else {
            for (const CellTask& t : m_cellTasks)
                body(t);
        }
    };

    // Per group: y0 = [w0; s0] (the projected direct light, and what the cell sends before
    // any light arrives) and the state x = [w; incoming fields], each (k + f S) x 3 m with
    // channel-major column blocks (column c * m + j: cell j, channel c).
    auto start = std::chrono::steady_clock::now();
    // The matrices of the last relight, resized in place (a no-op at the same size): the
    // solver's own, or this relight's when another holds them. `keep` is overwritten below,
    // so its matrices (moved there at the end of the last relight) serve as well.
    Scratch ownScratch;
    std::unique_lock<std::mutex> scratchLock(m_scratchMutex, std::try_to_lock);
    Scratch& buffers = scratchLock.owns_lock() ? m_scratch : ownScratch;
    if (keep) {
        auto take = [](std::vector<Mat>& to, std::vector<Mat>& from) {
            if (to.empty())
                to = std::move(from);
        };
        take(buffers.y0, keep->y0);
        take(buffers.x, keep->x);
        take(buffers.sent[0], keep->sent);
        take(buffers.sent[1], keep->notified);
    }
    // `sent`: what every cell sends, twice: the bounce loop reads one and writes the other.
    std::vector<Mat>&y0 = buffers.y0, &x = buffers.x;
    std::array<std::vector<Mat>, 2>& sent = buffers.sent;
    y0.resize(groups);
    x.resize(groups);
    for (auto& buffer : sent)
        buffer.resize(groups);
    for (int gi = 0; gi < groups; ++gi) {
        const Group& g = m_groups[gi];
        const int cols = 3 * static_cast<int>(g.cells.size());
        const int rows = exchange ? g.k + f * g.openCount : g.k;
        y0[gi].resize(rows, cols);
        x[gi].resize(rows, cols);
        if (exchange)
            for (auto& buffer : sent)
                buffer[gi].resize(f * g.openCount, cols);
    }
    // Gather direct light and project it onto the basis (and, between modules, onto what
    // the cell sends). A vertex's three channels are read in one pass over its record.
    std::vector<double> projected(m_cellTasks.size(), 0.0); // flops, per task
    auto taskIndex = [&](const CellTask& t) {
        return static_cast<std::size_t>(&t - m_cellTasks.data());
    };
    forCellTasks([&](const CellTask& t) {
        const Group& g = m_groups[t.group];
        const int n = g.vertices;
        // Only the cells with direct light are gathered and projected: most cells of a maze
        // see no light directly, and a zero column projects to zero exactly. Column
        // c * count + l of ed: the l-th lit cell's channel c.
        // Scratch per thread, kept: a slice's direct light is up to 190 KB.
        thread_local std::vector<float> edBuffer, projectionBuffer;
        thread_local std::vector<int> lit; // the lit cells, as offsets in the slice
        edBuffer.resize(static_cast<std::size_t>(n) * channels * t.count);
        Eigen::Map<Mat> ed(edBuffer.data(), n, channels * t.count);
        lit.clear();
        for (int i = 0; i < t.count; ++i) {
            const int cell = g.cells[t.begin + i];
            if (litCells && !(*litCells)[static_cast<std::size_t>(cell)])
                continue;
            const int l = static_cast<int>(lit.size());
            float* out[3];
            for (int c = 0; c < channels; ++c)
                out[c] = ed.col(c * t.count + l).data();
            if (gatherDirect(direct, cell, 0, channels, out) != 0)
                lit.push_back(i);
        }
        const int count = static_cast<int>(lit.size());
        const int rows = exchange ? g.k + f * g.openCount : g.k;
        projected[taskIndex(t)] = 2.0 * rows * n * count * channels;
        auto finish = [&](int column, int columns) { // the state and first send from y0
            const auto y = y0[t.group].middleCols(column, columns);
            auto xs = x[t.group].middleCols(column, columns);
            xs.topRows(g.k) = y.topRows(g.k);
            if (exchange) {
                // Before any light arrives, a cell sends s0.
                xs.bottomRows(f * g.openCount).setZero();
                sent[0][t.group].middleCols(column, columns) = y.bottomRows(f * g.openCount);
            }
        };
        if (count == t.count) { // every cell lit: ed has the layout of the blocks
            for (const Block& b : blocks(t, channels)) {
                projectProduct(g.ops->channels[b.op], g.k, ed.middleCols(b.scratch, b.count),
                               y0[t.group].middleCols(b.column, b.count));
                finish(b.column, b.count);
            }
            return;
        }
        const int m = static_cast<int>(g.cells.size());
        for (int c = 0; c < channels; ++c) {
            const int column = c * m + t.begin;
            auto y = y0[t.group].middleCols(column, t.count);
            y.setZero();
            if (count > 0) {
                projectionBuffer.resize(static_cast<std::size_t>(rows) * count);
                Eigen::Map<Mat> projection(projectionBuffer.data(), rows, count);
                projectProduct(g.ops->channels[g.channelOps == 1 ? 0 : c], g.k,
                               ed.middleCols(c * t.count, count), projection);
                for (int l = 0; l < count; ++l)
                    y.col(lit[l]) = projection.col(l);
            }
            finish(column, t.count);
        }
    });
    result.timings.project = msSince(start);
    for (double flops : projected)
        result.projectFlops += flops;

    // Bounce loop (Jacobi): every module sends fields through its open sides, the links
    // carry them to the cells they reach, and what arrives is new direct light there. One
    // parallel pass per iteration: each slice of cells pulls what its links bring from the
    // fields sent in the last iteration (sent[now]) and sends anew into sent[1 - now], so
    // no slice waits for another within an iteration, and what arrives is scratch.
    start = std::chrono::steady_clock::now();
    int now = 0;
    // The fields a cell received live in two buffers that the iterations write in turn: x's
    // bottom rows (odd iterations) and `otherFields` (even ones), so that when the loop stops
    // the last two iterates are both there for the tail (see below) at no extra traffic.
    // tailFactor: the factor of the last gain still to come.
    std::vector<Mat>& otherFields = buffers.otherFields;
    otherFields.resize(exchange ? groups : 0);
    float tailFactor = 0;
    bool lastInX = true; // which buffer the last iteration wrote (x while none ran)
    if (exchange) {
        const std::size_t tasks = m_cellTasks.size();
        // Per cell (flat index m_groupBase[g] + j): how much what arrives there changed in
        // the last iteration, and how much arrived, squared. Per cell and not per slice, so
        // that the sums do not depend on how the level is sliced, which follows the number
        // of worker threads (planTasks).
        std::vector<double>&change2 = buffers.change2, &norm2 = buffers.norm2;
        change2.assign(static_cast<std::size_t>(m_groupBase.back()), 0.0);
        norm2.assign(change2.size(), 0.0);
        for (int gi = 0; gi < groups; ++gi)
            otherFields[gi].resize(f * m_groups[gi].openCount, x[gi].cols());
        std::vector<double> changes; // per iteration: the squared change summed over cells
        // Iteration `round` (from 0) reads sent[round % 2] and writes the other buffer.
        auto iterateWith = [&]<int Channels>(int round, std::size_t ti) {
            const std::vector<Mat>& before = sent[round % 2];
            std::vector<Mat>& after = sent[1 - round % 2];
            const CellTask& t = m_cellTasks[ti];
            const Group& g = m_groups[t.group];
            const int fs = f * g.openCount;
            const int m = static_cast<int>(g.cells.size());
            const bool carries = g.ops->carry.size() > 0;
            // The links into the slice's cells are one run of m_links.
            const std::size_t linksEnd = m_linksInto[static_cast<std::size_t>(
                m_groupBase[t.group] + t.begin + t.count)];
            // A slice runs in runs of kLoopRun cells, from the links in to the sends out, so
            // that what a run touches (what arrives, its fields, y0, its sends: 12 KB for a
            // corridor) stays in L1 between the steps. Scratch, per thread: column c * n + i
            // is cell i of the run, channel c; `arrived` is what the links that end here
            // brought, carried on through the cell.
            thread_local std::vector<float> inBuffer, arrivedBuffer;
            const std::size_t scratch = static_cast<std::size_t>(fs) * Channels * kLoopRun;
            if (inBuffer.size() < scratch) {
                inBuffer.resize(scratch);
                arrivedBuffer.resize(scratch);
            }
            for (int first = 0; first < t.count; first += kLoopRun) {
                const int n = std::min(kLoopRun, t.count - first);
                Eigen::Map<Mat> in(inBuffer.data(), fs, Channels * n);
                Eigen::Map<Mat> arrived(arrivedBuffer.data(), fs, carries ? Channels * n : 0);
                in.setZero();
                arrived.setZero();
                for (int i = 0; i < n; ++i) {
                    const auto into =
                        static_cast<std::size_t>(m_groupBase[t.group] + t.begin + first + i);
                    for (std::size_t li = m_linksInto[into]; li < m_linksInto[into + 1]; ++li) {
                        const Link& l = m_links[li];
                        // What a link reads was sent by another cell, in L2 rather than L1:
                        // ask for a link's fields a few links ahead, so the loads overlap.
                        if (li + kPrefetchLinks < linksEnd) {
                            const Link& ahead = m_links[li + kPrefetchLinks];
                            const float* field = before[ahead.fromGroup].data() + ahead.fromOffset;
                            for (int c = 0; c < Channels; ++c)
                                __builtin_prefetch(field + c * ahead.fromChannelStride);
                        }
                        const bool carried = l.last && carries;
                        const float* from[3];
                        float *to[3], *also[3];
                        const float* field = before[l.fromGroup].data() + l.fromOffset;
                        for (int c = 0; c < Channels; ++c) {
                            from[c] = field + c * l.fromChannelStride;
                            to[c] = in.col(c * n + i).data() + l.toSlot * f;
                            also[c] = carried ? arrived.col(c * n + i).data() + l.toSlot * f
                                              : nullptr;
                        }
                        applyLink<Channels>(l, from, to, carried ? also : nullptr);
                    }
                }
                // What lands in a module is new direct light for it: what it sends next.
                // A cell's fields take what landed, and the change and the light that landed
                // are summed per cell, over its channels, in one pass (lane sums, reduced once
                // per cell: the order is the cell's own, however the level is sliced).
                lanes::Lanes16 moved2[kLoopRun] = {}, arrived2[kLoopRun] = {};
                // This iteration's fields go into one buffer, the last iteration's are read
                // from the other (x's start at zero: nothing has arrived before the first).
                using Fields = Eigen::Map<Mat, 0, Eigen::OuterStride<>>;
                Mat& xs = x[t.group];
                Mat& other = otherFields[t.group];
                const bool intoX = round % 2 == 1;
                for (int c = 0; c < Channels; ++c) {
                    const int column = c * m + t.begin + first;
                    Fields inX(xs.col(column).data() + g.k, fs, n, Eigen::OuterStride<>(xs.rows()));
                    Fields inOther(other.col(column).data(), fs, n, Eigen::OuterStride<>(fs));
                    Fields& fields = intoX ? inX : inOther;
                    const Fields& previous = intoX ? inOther : inX;
                    const auto landed = in.middleCols(c * n, n);
                    for (int i = 0; i < n; ++i) {
                        float* to = fields.col(i).data();
                        const float* was = previous.col(i).data();
                        const float* from = landed.col(i).data();
                        int r = 0;
                        for (; r + 16 <= fs; r += 16) {
                            const lanes::Lanes16 l = lanes::load(from + r);
                            const lanes::Lanes16 d = l - lanes::load(was + r);
                            moved2[i] += d * d;
                            arrived2[i] += l * l;
                            lanes::store(to + r, l);
                        }
                        if (r < fs) { // a field size that is not a multiple of 16
                            const int rest = fs - r;
                            const lanes::Lanes16 l = lanes::loadFirst(from + r, rest);
                            const lanes::Lanes16 d = l - lanes::loadFirst(was + r, rest);
                            moved2[i] += d * d;
                            arrived2[i] += l * l;
                            lanes::storeFirst(to + r, l, rest);
                        }
                    }
                    auto out = after[t.group].middleCols(column, n);
                    out = y0[t.group].middleCols(column, n).bottomRows(fs);
                    const Mat& exchangeOp = g.ops->channels[g.channelOps == 1 ? 0 : c].exchange;
                    small_product::addProduct(exchangeOp, fields, out);
                    if (carries)
                        small_product::addProduct(g.ops->carry, arrived.middleCols(c * n, n), out);
                }
                const std::size_t cell =
                    static_cast<std::size_t>(m_groupBase[t.group] + t.begin + first);
                for (int i = 0; i < n; ++i) {
                    change2[cell + i] = lanes::sum(moved2[i]);
                    norm2[cell + i] = lanes::sum(arrived2[i]);
                }
            }
        };
        auto iterate = [&](int round, std::size_t ti) {
            if (channels == 3)
                iterateWith.template operator()<3>(round, ti);
            else
                iterateWith.template operator()<1>(round, ti);
        };
        // After each iteration, once: has the light that arrives settled? The sums run in
        // cell order, whichever thread runs this, so the answer depends neither on timing
        // nor on the number of threads.
        auto another = [&](int round) {
            double change = 0, norm = 0;
            for (std::size_t cell = 0; cell < change2.size(); ++cell) {
                change += change2[cell];
                norm += norm2[cell];
            }
            changes.push_back(change);
            if (change <= m_settings.tolerance * m_settings.tolerance * norm)
                return false;
            if (round + 1 == m_settings.maxIterations)
                result.converged = false;
            return true;
        };
        // The coefficients w wait for the end: nothing in the loop reads them. The last send
        // is wasted once, after the last iteration (but kept for update()). The threads stay
        // in one parallel loop for all iterations (parallelRounds): starting one per
        // iteration cost about 3 us each on this VM, 8 % of maze16's loop.
        int rounds = 0;
        if (threadedLoop) {
            rounds = parallelRounds(m_partBegin, m_settings.maxIterations, iterate, another);
        } else {
            for (bool more = true; more && rounds < m_settings.maxIterations; ++rounds) {
                for (std::size_t t = 0; t < tasks; ++t)
                    iterate(rounds, t);
                more = another(rounds);
            }
        }
        result.iterations = rounds;
        now = rounds % 2;
        lastInX = rounds == 0 || (rounds - 1) % 2 == 1;
        // The bounces the loop did not run. Each iteration adds one more bounce between
        // modules, and once the slowest-decaying light dominates, what an iteration adds
        // shrinks by a steady ratio rho: the rest of the series is rho / (1 - rho) times
        // the last gain (the "ambient" estimate of progressive radiosity, here per field).
        // Added to the fields before they are read, it takes the error of stopping early
        // down tenfold on the sample levels (README, "The bounce loop's tail"). rho is the
        // ratio of the last two changes, summed in cell order: the same on any thread count.
        // Once the change is at float rounding (1e-6 of what arrived), there is no rest to
        // estimate, only noise that the factor would multiply.
        double arrived = 0;
        for (double n2 : norm2)
            arrived += n2;
        const bool settled = changes.empty() || changes.back() <= 1e-12 * arrived;
        if (m_settings.tail && rounds >= 2 && changes[rounds - 2] > 0 && !settled) {
            const double rho = std::sqrt(changes[rounds - 1] / changes[rounds - 2]);
            if (rho > 0 && rho < kTailMaxRatio)
                tailFactor = static_cast<float>(rho / (1 - rho));
        }
    }
    result.timings.propagate = msSince(start);

    // Reconstruct indirect light: the module's own bounces plus the light it received. An
    // answer larger than the caches is written past them: streaming stores do not read each
    // line in before writing it (the write-allocate that doubles a store's traffic).
    start = std::chrono::steady_clock::now();
    const bool stream = result.indirect.size() * sizeof(Vec3) >= m_settings.streamFromBytes;
    forCellTasks([&](const CellTask& t) {
        const Group& g = m_groups[t.group];
        // Column c * count + i of e: cell begin + i, channel c.
        thread_local std::vector<float> eBuffer;
        eBuffer.resize(static_cast<std::size_t>(paddedRowCount(g.vertices)) * channels * t.count);
        Eigen::Map<Mat> e(eBuffer.data(), paddedRowCount(g.vertices), channels * t.count);
        for (const Block& b : blocks(t, channels)) {
            const Channel& ch = g.ops->channels[b.op];
            auto xs = x[t.group].middleCols(b.column, b.count);
            auto out = e.middleCols(b.scratch, b.count);
            if (exchange) {
                // w = w0 + J c, from the fields the loop ended with and their tail: the last
                // iterate plus tailFactor times its gain over the one before (into x).
                auto fields = xs.bottomRows(f * g.openCount);
                const auto other = otherFields[t.group].middleCols(b.column, b.count);
                if (lastInX && tailFactor > 0)
                    fields += tailFactor * (fields - other);
                else if (!lastInX)
                    fields = (1 + tailFactor) * other - tailFactor * fields;
                xs.topRows(g.k) = y0[t.group].middleCols(b.column, b.count).topRows(g.k);
                small_product::addProduct(ch.receive.topRows(g.k), fields, xs.topRows(g.k));
            }
            reconstructProduct(ch, g.k, xs, out);
        }
        for (int i = 0; i < t.count; ++i) {
            const float* values[3];
            for (int c = 0; c < channels; ++c)
                values[c] = e.col(c * t.count + i).data();
            writeIndirect(result.indirect, g.cells[t.begin + i], channels, values, stream);
        }
#if defined(__SSE2__)
        if (stream) // the streaming stores are seen by others only after a fence
            _mm_sfence();
#endif
    });
    result.timings.reconstruct = msSince(start);

    // Keep each cell's final state for probes (a few thousand small vectors: skipped when
    // nothing reads them), and the bounce loop's state for the next layout's update().
    if (keepState)
        keepCellState(result, y0, x, singleChannel);
    if (keep) {
        // What the cells send, with the same tail as the fields they received (linear in
        // them: s = s0 + X c), so that update() starts from a consistent state.
        // Only the columns the loop wrote: one channel's of three on the grey path.
        if (tailFactor > 0)
            for (int gi = 0; gi < groups; ++gi) {
                const int cols = channels * static_cast<int>(m_groups[gi].cells.size());
                auto last = sent[now][gi].leftCols(cols);
                last += tailFactor * (last - sent[1 - now][gi].leftCols(cols));
            }
        keep->channels = channels;
        keep->cellSlot = m_cellSlot;
        keep->groupCells.clear();
        keep->sentNorm2 = 0;
        for (int gi = 0; gi < groups; ++gi) {
            const int m = static_cast<int>(m_groups[gi].cells.size());
            keep->groupCells.push_back(m);
            if (exchange)
                keep->sentNorm2 += sent[now][gi].leftCols(channels * m).squaredNorm();
        }
        // Handed over, not copied: the next relight takes them back (above). The other
        // send buffer, no longer read, becomes the copy of what was sent.
        keep->y0 = std::exchange(y0, {});
        keep->x = std::exchange(x, {});
        keep->notified = std::exchange(sent[1 - now], {});
        keep->notified.resize(static_cast<std::size_t>(groups));
        for (int gi = 0; gi < groups; ++gi)
            keep->notified[gi] = sent[now][gi];
        keep->sent = std::exchange(sent[now], {});
    }
    return result;
}

// Every column starts on 64 bytes. With a column of 324 floats (a module's vertices at
// resolution 8) or 38 (k 22 plus a field), three of every four columns started inside a
// cache line, and every 64-byte load of a product's operator split across two: in
// isolation, the padded operator's product ran 1.5-1.75x faster (38 x 324 times 324 x 48:
// 14.0 -> 8.0 us; 324 x 64 times 64 x 144: 64.1 -> 42.0 us, and 36.0 when the output's
// columns are padded too, as the reconstruction's are). Products use topRows(rows).
Eigen::MatrixXf MrtSolver::paddedRows(const Eigen::MatrixXd& m) {
    Eigen::MatrixXf padded =
        Eigen::MatrixXf::Zero(paddedRowCount(static_cast<int>(m.rows())), m.cols());
    padded.topRows(m.rows()) = m.cast<float>();
    return padded;
}

void MrtSolver::reconstructProduct(const Channel& ch, int k,
                                   const Eigen::Ref<const Eigen::MatrixXf>& xs,
                                   Eigen::Ref<Eigen::MatrixXf> out) const {
    const bool exchange = m_settings.depth > 0;
    if (!ch.reconstructBf16.empty())
        bf16::setProduct(ch.reconstructBf16, exchange ? xs : xs.topRows(k), out);
    else if (exchange)
        small_product::setProduct(ch.reconstruct, xs, out);
    else
        small_product::setProduct(ch.reconstruct.leftCols(k), xs.topRows(k), out);
}

void MrtSolver::projectProduct(const Channel& ch, int k,
                               const Eigen::Ref<const Eigen::MatrixXf>& ed,
                               Eigen::Ref<Eigen::MatrixXf> out) const {
    const bool exchange = m_settings.depth > 0;
    if (!ch.projectBf16.empty())
        bf16::setProduct(ch.projectBf16, ed, out);
    else
        small_product::setProduct(ch.project.topRows(exchange ? out.rows() : k), ed, out);
}

MrtSolver::Blocks MrtSolver::blocks(const CellTask& t, int channels) const {
    const Group& g = m_groups[t.group];
    const int m = static_cast<int>(g.cells.size());
    Blocks out;
    if (g.channelOps == 1 && t.begin == 0 && t.count == m) {
        // A grey group in one slice: its channels' columns are contiguous, one operator.
        out.list[0] = {0, 0, 0, channels * m};
        out.size = 1;
        return out;
    }
    for (int c = 0; c < channels; ++c)
        out.list[c] = {g.channelOps == 1 ? 0 : c, c * m + t.begin, c * t.count, t.count};
    out.size = channels;
    return out;
}

int MrtSolver::gatherDirect(const std::vector<Vec3>& direct, int cell, int first, int channels,
                            float* const* out) const {
    const Vec3* d = direct.data() + m_mesh.cellFirstVertex(cell);
    const int n = m_mesh.cellVertexCount(cell);
    int nonZero = 0;
    if (channels == 3 && first == 0) {
        // One pass over the records; the test for light is folded in without a branch, so
        // that the loop stays a straight run of loads, conversions and stores.
        float *r = out[0], *g = out[1], *b = out[2];
        for (int i = 0; i < n; ++i) {
            r[i] = static_cast<float>(d[i][0]);
            g[i] = static_cast<float>(d[i][1]);
            b[i] = static_cast<float>(d[i][2]);
            nonZero |= (r[i] != 0) | (g[i] != 0) << 1 | (b[i] != 0) << 2;
        }
        return nonZero;
    }
    for (int c = 0; c < channels; ++c) {
        float* o = out[c];
        int any = 0;
        for (int i = 0; i < n; ++i) {
            o[i] = static_cast<float>(d[i][first + c]);
            any |= o[i] != 0;
        }
        nonZero |= any << c;
    }
    return nonZero;
}

void MrtSolver::writeIndirect(std::vector<Vec3>& out, int cell, int channels,
                              const float* const* values, bool stream) const {
    Vec3* o = out.data() + m_mesh.cellFirstVertex(cell);
    const int n = m_mesh.cellVertexCount(cell);
    const float *r = values[0], *g = channels == 3 ? values[1] : r, *b = channels == 3 ? values[2] : r;
#if !defined(__SSE2__)
    stream = false;
#endif
    if (!stream) {
        for (int i = 0; i < n; ++i)
            o[i] = {r[i], g[i], b[i]};
        return;
    }
#if defined(__SSE2__)
    // Two vertices are 48 bytes, three 16-byte halves: from a vertex on a 16-byte boundary,
    // the pair goes out in three streaming stores. A vertex before the first boundary and
    // one after the last pair are stored as usual.
    int i = 0;
    if (reinterpret_cast<std::uintptr_t>(o) % 16 != 0) {
        o[0] = {r[0], g[0], b[0]};
        i = 1;
    }
    for (; i + 1 < n; i += 2) {
        double* d = &o[i].x;
        _mm_stream_pd(d, _mm_set_pd(g[i], r[i]));
        _mm_stream_pd(d + 2, _mm_set_pd(r[i + 1], b[i]));
        _mm_stream_pd(d + 4, _mm_set_pd(b[i + 1], g[i + 1]));
    }
    if (i < n)
        o[i] = {r[i], g[i], b[i]};
#endif
}

void MrtSolver::keepCellState(MrtResult& result, const std::vector<Eigen::MatrixXf>& y0,
                              const std::vector<Eigen::MatrixXf>& x, bool singleChannel) const {
    const int f = m_fieldSize;
    const bool exchange = m_settings.depth > 0;
    const std::size_t cells = m_cellSlot.size();
    result.coefficients.resize(cells * 3);
    result.directCoefficients.resize(cells * 3);
    result.incomingFields.resize(cells * 12);
    for (std::size_t cell = 0; cell < cells; ++cell) {
        const auto [gi, j] = m_cellSlot[cell];
        const Group& g = m_groups[gi];
        const int m = static_cast<int>(g.cells.size());
        for (int c = 0; c < 3; ++c) {
            const int col = (singleChannel ? 0 : c) * m + j;
            result.coefficients[cell * 3 + c] = x[gi].col(col).head(g.k);
            result.directCoefficients[cell * 3 + c] = y0[gi].col(col).head(g.k);
            if (!exchange)
                continue;
            for (int s = 0; s < 4; ++s)
                if (g.slot[s] >= 0)
                    result.incomingFields[(cell * 3 + c) * 4 + s] =
                        x[gi].col(col).segment(g.k + g.slot[s] * f, f);
        }
    }
}

} // namespace mrt
