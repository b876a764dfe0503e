// MrtSolver::update: relighting after an edit from the previous answer's bounce-loop state,
// computing again only the cells the change reaches (see MrtSolver.h).

#include "mrt/runtime/MrtSolver.h"

#include "runtime/ApplyLink.h"

#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>

namespace mrt {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

} // namespace

MrtResult MrtSolver::update(const std::vector<Vec3>& direct, bool singleChannel, bool keepState,
                            const std::vector<std::uint8_t>* litCells, const Change& change,
                            std::vector<Vec3> indirect, WarmState& state) const {
    const WarmState& previous = state;
    const int cells = static_cast<int>(m_cellSlot.size());
    const int channels = singleChannel ? 1 : 3;
    MRT_CHECK(direct.size() == m_mesh.vertices().size(), "%zu direct values for %zu vertices",
              direct.size(), m_mesh.vertices().size());
    MRT_CHECK(!singleChannel || allGrey(), "a single channel needs grey albedo everywhere");
    MRT_CHECK(previous.channels == channels, "previous state has %d channels, not %d",
              previous.channels, channels);
    MRT_CHECK(static_cast<int>(change.previousOf.size()) == cells &&
                  static_cast<int>(change.directChanged.size()) == cells,
              "change for %zu cells, solver has %d", change.previousOf.size(), cells);
    MRT_CHECK(indirect.size() == direct.size(), "%zu indirect values for %zu vertices",
              indirect.size(), direct.size());
    MRT_CHECK(!litCells || static_cast<int>(litCells->size()) == cells,
              "%zu lit flags for %d cells", litCells ? litCells->size() : 0, cells);
    using Mat = Eigen::MatrixXf;
    const int f = m_fieldSize;
    const bool exchange = m_settings.depth > 0;
    const int groups = static_cast<int>(m_groups.size());
    const bool threaded = cells >= 64;
    auto forRange = [&](std::size_t count, std::size_t grain,
                        const std::function<void(std::size_t, std::size_t)>& body) {
        if (threaded && count >= 2 * grain)
            parallelFor(count, grain, body);
        else
            body(0, count);
    };
    MrtResult result;
    result.indirect = std::move(indirect);

    // The state of this layout: kept cells bring theirs, new ones start dark. In place when
    // every kept cell keeps its group and column (a rotation, a light moved); else copied.
    auto start = std::chrono::steady_clock::now();
    std::vector<int> groupCells;
    for (const Group& g : m_groups)
        groupCells.push_back(static_cast<int>(g.cells.size()));
    bool inPlace = previous.groupCells == groupCells;
    for (int cell = 0; cell < cells && inPlace; ++cell) {
        const int p = change.previousOf[static_cast<std::size_t>(cell)];
        inPlace = p < 0 || previous.cellSlot[static_cast<std::size_t>(p)] ==
                               m_cellSlot[static_cast<std::size_t>(cell)];
    }
    WarmState copied;
    WarmState& next = inPlace ? state : copied;
    if (!inPlace) {
        next.channels = channels;
        next.groupCells = groupCells;
        next.y0.resize(groups);
        next.x.resize(groups);
        next.sent.resize(groups);
        next.notified.resize(groups);
        for (int gi = 0; gi < groups; ++gi) {
            const Group& g = m_groups[gi];
            const int m = groupCells[gi];
            const int rows = exchange ? g.k + f * g.openCount : g.k;
            next.y0[gi].resize(rows, channels * m);
            next.x[gi].resize(rows, channels * m);
            if (exchange) {
                next.sent[gi].resize(f * g.openCount, channels * m);
                next.notified[gi].resize(f * g.openCount, channels * m);
            }
        }
    }
    next.cellSlot = m_cellSlot;
    std::vector<int> project; // cells whose projected direct light is computed again
    for (int cell = 0; cell < cells; ++cell) {
        const auto [gi, j] = m_cellSlot[static_cast<std::size_t>(cell)];
        const int m = next.groupCells[gi];
        const int p = change.previousOf[static_cast<std::size_t>(cell)];
        if (p < 0 || change.directChanged[static_cast<std::size_t>(cell)])
            project.push_back(cell);
        for (int c = 0; c < channels; ++c) {
            const int col = c * m + j;
            if (p < 0) {
                next.x[gi].col(col).setZero();
                if (exchange) {
                    next.sent[gi].col(col).setZero();
                    next.notified[gi].col(col).setZero();
                }
                continue;
            }
            if (inPlace)
                continue;
            const auto [pg, pj] = previous.cellSlot[static_cast<std::size_t>(p)];
            const int pcol = c * previous.groupCells[pg] + pj;
            next.y0[gi].col(col) = previous.y0[pg].col(pcol);
            next.x[gi].col(col) = previous.x[pg].col(pcol);
            if (exchange) {
                next.sent[gi].col(col) = previous.sent[pg].col(pcol);
                next.notified[gi].col(col) = previous.notified[pg].col(pcol);
            }
        }
    }

    // Project the direct light of the cells where it may have changed, group by group (one
    // product per group and channel operator over the lit columns).
    {
        std::vector<std::vector<int>> byGroup(groups);
        for (int cell : project)
            byGroup[m_cellSlot[static_cast<std::size_t>(cell)].first].push_back(cell);
        for (int gi = 0; gi < groups; ++gi) {
            const Group& g = m_groups[gi];
            const int m = next.groupCells[gi], n = g.vertices;
            for (int c = 0; c < channels; ++c) {
                std::vector<int> lit;
                Mat ed(n, static_cast<int>(byGroup[gi].size()));
                for (int cell : byGroup[gi]) {
                    const int col = c * m + m_cellSlot[static_cast<std::size_t>(cell)].second;
                    next.y0[gi].col(col).setZero();
                    if (litCells && !(*litCells)[static_cast<std::size_t>(cell)])
                        continue;
                    float* out = ed.col(static_cast<int>(lit.size())).data();
                    if (gatherDirect(direct, cell, c, 1, &out))
                        lit.push_back(col);
                }
                if (lit.empty())
                    continue;
                const Channel& ch = g.ops->channels[g.channelOps == 1 ? 0 : c];
                Mat y(next.y0[gi].rows(), static_cast<Eigen::Index>(lit.size()));
                projectProduct(ch, g.k, ed.leftCols(static_cast<int>(lit.size())), y);
                for (std::size_t i = 0; i < lit.size(); ++i)
                    next.y0[gi].col(lit[i]) = y.col(static_cast<int>(i));
            }
        }
        if (!exchange) // no exchange: the state is the projected direct light
            for (int cell : project) {
                const auto [gi, j] = m_cellSlot[static_cast<std::size_t>(cell)];
                for (int c = 0; c < channels; ++c) {
                    const int col = c * next.groupCells[gi] + j;
                    next.x[gi].col(col) = next.y0[gi].col(col);
                }
            }
    }
    result.timings.project = msSince(start);

    // Rounds of updates (Jacobi, as the bounce loop): every cell of the round pulls what its
    // sources send, computes its state and what it sends; one whose sent fields moved away
    // from what its destinations last heard by more than the threshold puts them in the next
    // round. A kept cell outside every round keeps its state, and its vertices their values.
    start = std::chrono::steady_clock::now();
    std::vector<std::uint8_t> updated(static_cast<std::size_t>(cells), 0);
    for (int cell : project)
        updated[static_cast<std::size_t>(cell)] = 1; // its vertices are written, at least
    int cellUpdates = 0, rounds = 0;
    bool fellBack = false;
    if (exchange) {
        const LevelGrid& grid = m_mesh.grid();
        std::vector<std::uint8_t> inRound(static_cast<std::size_t>(cells), 0);
        std::vector<int> round;
        auto add = [&](int cell) {
            if (cell >= 0 && !inRound[static_cast<std::size_t>(cell)]) {
                inRound[static_cast<std::size_t>(cell)] = 1;
                round.push_back(cell);
            }
        };
        for (int cell : project)
            add(cell);
        const int depth = m_settings.depth;
        for (const auto& [px, pz] : change.positions)
            for (int dz = -depth; dz <= depth; ++dz)
                for (int dx = -depth; dx <= depth; ++dx)
                    if (std::abs(dx) + std::abs(dz) <= depth)
                        add(grid.cellAt(px + dx, pz + dz));
        // Destinations of each cell's links (cell -> the cells it sends to), for the telling.
        std::vector<std::size_t> outStart(static_cast<std::size_t>(cells) + 1, 0);
        for (const Link& l : m_links)
            ++outStart[static_cast<std::size_t>(m_groups[l.fromGroup].cells[l.fromCell]) + 1];
        for (std::size_t i = 1; i < outStart.size(); ++i)
            outStart[i] += outStart[i - 1];
        std::vector<int> outTo(m_links.size());
        {
            std::vector<std::size_t> fill(outStart.begin(), outStart.end() - 1);
            for (const Link& l : m_links)
                outTo[fill[static_cast<std::size_t>(m_groups[l.fromGroup].cells[l.fromCell])]++] =
                    m_groups[l.toGroup].cells[l.toCell];
        }
        // A cell tells its destinations when its sent fields (all channels) moved by more than
        // updateTolerance times the RMS sent field of a cell.
        const double scale = previous.sentNorm2 / std::max(1, cells);
        const double threshold2 =
            m_settings.updateTolerance * m_settings.updateTolerance * scale;
        std::vector<std::size_t> offset;
        std::vector<float> scratch;
        const double budget = m_settings.updatePasses * cells;
        while (!round.empty()) {
            if (rounds == m_settings.maxIterations || cellUpdates + round.size() > budget) {
                fellBack = rounds < m_settings.maxIterations;
                break;
            }
            ++rounds;
            cellUpdates += static_cast<int>(round.size());
            // New state and sent fields of every cell of the round, into scratch.
            offset.assign(round.size() + 1, 0);
            for (std::size_t i = 0; i < round.size(); ++i) {
                const Group& g = m_groups[m_cellSlot[static_cast<std::size_t>(round[i])].first];
                offset[i + 1] = offset[i] + static_cast<std::size_t>(
                                                channels * (g.k + 2 * f * g.openCount));
            }
            scratch.resize(offset.back());
            forRange(round.size(), 8, [&](std::size_t b, std::size_t e) {
                float arrived[4 * 64];
                for (std::size_t i = b; i < e; ++i) {
                    const int cell = round[i];
                    const auto [gi, j] = m_cellSlot[static_cast<std::size_t>(cell)];
                    const Group& g = m_groups[gi];
                    const int m = next.groupCells[gi], fs = f * g.openCount, rows = g.k + fs;
                    const bool carries = g.ops->carry.size() > 0;
                    const std::size_t first = m_linksInto[static_cast<std::size_t>(m_groupBase[gi] + j)];
                    const std::size_t last = m_linksInto[static_cast<std::size_t>(m_groupBase[gi] + j) + 1];
                    for (int c = 0; c < channels; ++c) {
                        float* xs = scratch.data() + offset[i] + c * (rows + fs);
                        Eigen::Map<Eigen::VectorXf> xNew(xs, rows), sNew(xs + rows, fs);
                        Eigen::Map<Eigen::VectorXf> in(xs + g.k, fs), carried(arrived, fs);
                        in.setZero();
                        carried.setZero();
                        for (std::size_t li = first; li < last; ++li) {
                            const Link& l = m_links[li];
                            const int mf = next.groupCells[l.fromGroup];
                            const float* from = next.sent[l.fromGroup].col(c * mf + l.fromCell).data() +
                                                l.fromSlot * f;
                            float* to = xs + g.k + l.toSlot * f;
                            float* also = arrived + l.toSlot * f;
                            applyLink<1>(l, &from, &to, l.last && carries ? &also : nullptr);
                        }
                        const int col = c * m + j;
                        const Channel& ch = g.ops->channels[g.channelOps == 1 ? 0 : c];
                        xNew.head(g.k) = next.y0[gi].col(col).head(g.k);
                        xNew.head(g.k).noalias() += ch.receive.topRows(g.k) * in;
                        sNew = next.y0[gi].col(col).tail(fs);
                        sNew.noalias() += ch.exchange * in;
                        if (carries)
                            sNew.noalias() += g.ops->carry * carried;
                    }
                }
            });
            // Commit, and tell the destinations of what moved enough.
            std::vector<int> told;
            for (int cell : round)
                inRound[static_cast<std::size_t>(cell)] = 0;
            for (std::size_t i = 0; i < round.size(); ++i) {
                const int cell = round[i];
                const auto [gi, j] = m_cellSlot[static_cast<std::size_t>(cell)];
                const Group& g = m_groups[gi];
                const int m = next.groupCells[gi], fs = f * g.openCount, rows = g.k + fs;
                double moved2 = 0;
                for (int c = 0; c < channels; ++c) {
                    const float* xs = scratch.data() + offset[i] + c * (rows + fs);
                    const int col = c * m + j;
                    next.x[gi].col(col) = Eigen::Map<const Eigen::VectorXf>(xs, rows);
                    next.sent[gi].col(col) = Eigen::Map<const Eigen::VectorXf>(xs + rows, fs);
                    moved2 += (next.sent[gi].col(col) - next.notified[gi].col(col)).squaredNorm();
                }
                updated[static_cast<std::size_t>(cell)] = 1;
                if (moved2 <= threshold2)
                    continue;
                for (int c = 0; c < channels; ++c)
                    next.notified[gi].col(c * m + j) = next.sent[gi].col(c * m + j);
                told.push_back(cell);
            }
            round.clear();
            for (int cell : told)
                for (std::size_t o = outStart[static_cast<std::size_t>(cell)];
                     o < outStart[static_cast<std::size_t>(cell) + 1]; ++o)
                    add(outTo[o]);
        }
    }
    result.timings.propagate = msSince(start);
    if (fellBack) {
        // The change reaches most of the level: relight it whole (its answer and state).
        std::vector<Vec3> storage = std::move(result.indirect);
        MrtResult full =
            relight(direct, singleChannel, keepState, litCells, std::move(storage), &state);
        full.timings.project += result.timings.project;
        full.timings.propagate += result.timings.propagate;
        full.cellsUpdated = cells;
        full.cellUpdates = cellUpdates;
        full.fellBack = true;
        return full;
    }
    result.iterations = rounds;
    result.converged = rounds < m_settings.maxIterations || !exchange;

    // Reconstruct the vertices of the updated cells, one product per group and operator.
    start = std::chrono::steady_clock::now();
    {
        std::vector<std::vector<int>> byGroup(groups);
        int touched = 0;
        for (int cell = 0; cell < cells; ++cell)
            if (updated[static_cast<std::size_t>(cell)]) {
                byGroup[m_cellSlot[static_cast<std::size_t>(cell)].first].push_back(cell);
                result.updatedCells.push_back(cell);
                ++touched;
            }
        std::vector<int> work; // groups with updated cells
        for (int gi = 0; gi < groups; ++gi)
            if (!byGroup[gi].empty())
                work.push_back(gi);
        forRange(work.size(), 1, [&](std::size_t b, std::size_t e) {
            for (std::size_t w = b; w < e; ++w) {
                const int gi = work[w];
                const Group& g = m_groups[gi];
                const int m = next.groupCells[gi];
                const auto& list = byGroup[gi];
                std::array<Mat, 3> out;
                for (int c = 0; c < channels; ++c) {
                    Mat xs(next.x[gi].rows(), static_cast<int>(list.size()));
                    for (std::size_t i = 0; i < list.size(); ++i)
                        xs.col(static_cast<int>(i)) = next.x[gi].col(
                            c * m + m_cellSlot[static_cast<std::size_t>(list[i])].second);
                    out[c].resize(paddedRowCount(g.vertices), xs.cols());
                    reconstructProduct(g.ops->channels[g.channelOps == 1 ? 0 : c], g.k, xs, out[c]);
                }
                for (std::size_t i = 0; i < list.size(); ++i) {
                    const float* values[3];
                    for (int c = 0; c < channels; ++c)
                        values[c] = out[c].col(static_cast<int>(i)).data();
                    writeIndirect(result.indirect, list[i], channels, values);
                }
            }
        });
        result.cellsUpdated = touched;
    }
    result.cellUpdates = cellUpdates;
    result.timings.reconstruct = msSince(start);

    if (keepState)
        keepCellState(result, next.y0, next.x, singleChannel);
    next.sentNorm2 = 0;
    if (exchange)
        for (int gi = 0; gi < groups; ++gi)
            next.sentNorm2 += next.sent[gi].leftCols(channels * groupCells[gi]).squaredNorm();
    if (!inPlace)
        state = std::move(copied);
    return result;
}

} // namespace mrt
