#pragma once

#include "mrt/geometry/LevelMesh.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/Bf16Operator.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace mrt {

/// Deepest light propagation between modules: light crossing up to this many - 1 empty cells.
inline constexpr int kMaxMrtDepth = 4;

/// How a per-vertex product multiplies: the reconstruction (e_ind = [R | Pin] [w; c] at
/// every vertex, the largest product of a relight) or the projection ([w0; s0] = [P; Q + G P]
/// e_d, the direct light onto the basis and the first sends). In float, or with the operator
/// and the vectors it meets rounded to bfloat16 and the sums in float (AVX512-BF16 dot
/// products, two multiply-adds per lane). Both products lie outside the bounce loop: the
/// loop's own arithmetic stays float, and the rounding enters once on each side of it.
enum class Precision { Float32, BFloat16 };

/// "fp32" / "bf16", and back (nothing for another name).
const char* precisionName(Precision precision);
std::optional<Precision> precisionFromName(const std::string& name);

/// Settings of the modular solve.
struct MrtSettings {
    BasisType basis = BasisType::Hybrid;
    int k = 16;              ///< basis vectors per module (clamped to what each basis holds)
    /// 0: each module alone; 1: neighbours; 2: also two cells away, across one cell without
    /// touching it (CEDEC's choice); 3, 4: across two or three cells.
    int depth = 2;
    /// Light still travelling when a link ends (it arrived `depth` cells away and would cross
    /// that cell untouched) is sent on from there in the next bounce iteration, so free flight
    /// is never cut off: depth then only trades links for iterations. Off: the truncation of
    /// CEDEC's runtime, where such light is lost (maze16 at depth 2: 5 % darker).
    bool carry = true;
    /// Stop the bounce loop when the fields change less than this (relative). 1e-3 costs 7
    /// iterations on the default maze and changes its error against the reference by 0.3 %
    /// of itself compared with 1e-4 (10 iterations).
    double tolerance = 1e-3;
    int maxIterations = 100;
    /// When the loop stops, add the bounces it did not run: the last iteration's gain times
    /// rho / (1 - rho), rho the ratio of its last two changes (while rho < 0.99). It takes the
    /// error of stopping early down 5-20x on the sample levels (maze16 at 1e-3: 6.7e-4 ->
    /// 7e-5 of the converged answer) for about 1 % of a relight; off: the loop's last
    /// iterate, as before.
    bool tail = true;
    /// relight() writes an answer of at least this many bytes with streaming stores, past the
    /// caches it would not fit in anyway; the values are the same. Measured minima of the
    /// reconstruction: 4 096 modules (32 MB) 3.6-4.1 against 3.9-4.8 ms; 1 024 (8 MB) 0.84
    /// against 0.70-0.74, where the answer stays in cache and streaming loses.
    std::size_t streamFromBytes = std::size_t(16) << 20;
    /// The reconstruction's arithmetic (see Precision); the bench's "Vertex products in
    /// bfloat16" table gives what bfloat16 saves and costs on each sample level. Light
    /// probes read the cells' state in the same precision (LightProbes).
    Precision reconstruct = Precision::Float32;
    /// The projection's arithmetic (see Precision): the direct light at the vertices is
    /// rounded to bfloat16 before it meets [P; Q + G P] (a relative 2^-9 per value).
    Precision project = Precision::Float32;
    /// update(): a cell tells the cells its light reaches to update again once what it sends
    /// has changed by more than this, relative to the RMS of all sent fields. What is not
    /// told is the update's residual: at most this fraction of the sent light per cell.
    double updateTolerance = 1e-4;
    /// update() relights the whole level instead once its cell updates would exceed this many
    /// passes over the level: one cell at a time costs several times more per cell than the
    /// whole loop's products over every cell of a variant at once.
    double updatePasses = 3;
};

/// Stage timings of one relight, milliseconds.
struct MrtTimings {
    double project = 0;     ///< w = B_d+ e_d and the direct light's outgoing fields
    double propagate = 0;   ///< the bounce loop between modules
    double reconstruct = 0; ///< e_ind = B_ind w + injected light, at every vertex
};

/// Result of one relight.
struct MrtResult {
    std::vector<Vec3> indirect; ///< W/m^2 per vertex: all light but the direct
    MrtTimings timings;
    int iterations = 0;         ///< bounce-loop iterations (0 at depth 0)
    bool converged = true;
    /// Floating-point operations of the projection as run: only columns with direct light
    /// are projected, so this is below Work::project, which counts every column.
    double projectFlops = 0;
    /// Final basis coefficients w of each cell, [cell * 3 + channel] (k of the cell's variant):
    /// its direct light plus all light it received, projected (what probes read).
    std::vector<Eigen::VectorXf> coefficients;
    /// The part of `coefficients` that the cell's own direct light gives, w0 = B_d+ e_d (what
    /// probes read when they see direct light through the basis, ProbeDirect::Basis).
    std::vector<Eigen::VectorXf> directCoefficients;
    /// Final incoming light field coefficients, [(cell * 3 + channel) * 4 + local side]; empty
    /// where the side is a wall or nothing arrives (depth 0).
    std::vector<Eigen::VectorXf> incomingFields;
    /// After update(): cells whose vertices were written (their state or direct light was
    /// computed again), cell updates over all rounds, and whether it gave up and relit all.
    int cellsUpdated = -1;
    int cellUpdates = 0;
    bool fellBack = false;
    std::vector<int> updatedCells; ///< after update() without falling back: the cells written
};

/// The modular runtime (DESIGN.md section 2). Per module, w = B_d+ e_d and
/// e_ind = B_ind w. Between modules, each open side carries a light field on the interface
/// basis: a module sends Pout of its radiosity (direct part exactly, indirect through the
/// basis), the neighbour receives it (the field is in the receiver's frame), and what lands
/// on its surfaces (Pin) acts as new direct light, projected by its basis; at depth 2 light
/// also crosses one cell without touching it (Pthrough) to the module beyond, and with carry
/// what is still travelling where a link ends is sent on from there in the next iteration.
/// A loop repeats the exchange (one more bounce between modules each time) until the fields
/// change less than the tolerance. Operators are composed per module variant and side at construction;
/// the links between cells are the pair operators (identity for neighbours, Pthrough for
/// two cells away). Float arithmetic on double precomputes.
class MrtSolver {
public:
    /// A link in grid terms: light leaving a cell through `fromSide` reaches the cell at
    /// offset (dx, dz) through its `toSide`, after crossing cells with these turns.
    struct WorldLink {
        int dx = 0, dz = 0;
        Side fromSide = Side::North, toSide = Side::North;
        std::vector<int> turns;
    };
    /// The pair links of cells by the open sides of their neighbourhood (the cells within
    /// `depth` steps), kept across solvers: after a layout edit only the cells whose
    /// neighbourhood changed (those within depth of the edit) are recomposed.
    /// Also each variant's composed operators, by module and the settings they depend on (the
    /// module and interface operators are held, so their addresses cannot be reused).
    struct VariantOperators;
    struct LinkCache {
        std::map<std::string, std::vector<WorldLink>> byNeighbourhood;
        int recomposed = 0; ///< cells whose links were walked (counts add up over solvers)
        int reused = 0;     ///< cells whose links came from the cache
        struct OperatorsEntry {
            std::shared_ptr<const PrecomputedModule> module;
            std::shared_ptr<const InterfaceOperators> interfaces;
            std::shared_ptr<const VariantOperators> operators;
        };
        std::map<std::tuple<const void*, const void*, int, int, int, int, int>, OperatorsEntry>
            byVariant;
        int variantsComposed = 0; ///< variants whose operators were composed
        int variantsReused = 0;   ///< variants whose operators came from the cache
    };

    MrtSolver(const Level& level, const LevelMesh& mesh, ModuleCache& cache,
              const MrtSettings& settings, const CacheLog& log = {},
              LinkCache* linkCache = nullptr);

    const MrtSettings& settings() const { return m_settings; }
    /// The smallest k any module runs with (its basis may hold fewer than requested).
    int usedK() const { return m_usedK; }
    /// Distinct module variants (type + albedos) in the level.
    int variantCount() const { return static_cast<int>(m_groups.size()); }
    /// Ordered module pairs that exchange light: neighbours and (depth 2) two cells away.
    int neighbourLinks() const { return m_neighbourCount; }
    int throughLinks() const { return static_cast<int>(m_links.size()) - m_neighbourCount; }

    /// The bounce loop's state after relight() or update(), kept so that the solver of the
    /// next layout can start from it. Per group of the solver that made it (column c * m + j
    /// is cell j's channel c): the state x, the projected direct light y0 = [w0; s0] (see
    /// Channel::project), the fields each cell sends, and the sent fields its destinations
    /// last updated for.
    struct WarmState {
        std::vector<Eigen::MatrixXf> y0, x, sent, notified;
        std::vector<std::pair<int, int>> cellSlot; ///< cell -> (group, index within group)
        std::vector<int> groupCells;               ///< cells per group
        int channels = 0;     ///< 1 or 3; 0: empty
        double sentNorm2 = 0; ///< squared norm of every sent field: the scale of thresholds
    };
    /// What changed between the layout `WarmState` was made for and this solver's.
    struct Change {
        std::vector<int> previousOf; ///< cell -> its index before, -1 when new or changed
        std::vector<std::uint8_t> directChanged; ///< cell -> 1 when its direct light may differ
        /// Grid positions (x, z) where a cell appeared, went or changed: the links of every
        /// cell within `depth` steps may differ.
        std::vector<std::pair<int, int>> positions;
    };
    /// Indirect irradiance at every vertex from the direct irradiance at every vertex. With
    /// `singleChannel` (allowed when allGrey() and the direct light is grey, r = g = b), only the
    /// first channel is computed and copied: exact, a third of the work. Without `keepState`
    /// the result has no coefficients and incoming fields (what only probes read).
    /// `litCells` (optional, one flag per cell) marks the cells that may have direct light:
    /// the others are known to be exactly zero and are not read. `storage` lends the result's
    /// indirect vector (its capacity is reused: no fresh pages per relight). `keep` (optional)
    /// receives the bounce loop's state, for update() after the next edit.
    MrtResult relight(const std::vector<Vec3>& direct, bool singleChannel = false,
                      bool keepState = true, const std::vector<std::uint8_t>* litCells = nullptr,
                      std::vector<Vec3> storage = {}, WarmState* keep = nullptr) const;
    /// True when every module variant has grey albedo (one operator for all channels).
    bool allGrey() const;

    /// relight(), but starting from `state` (same settings, the previous layout's solver)
    /// and computing again only the cells the change reaches: the cells whose direct light or
    /// links changed update from what their sources send, and a cell whose sent fields then
    /// change by more than updateTolerance (see MrtSettings) makes the cells it sends to update
    /// in the next round. `indirect` holds the previous indirect light at this mesh's vertex
    /// offsets for the kept cells; only the updated cells are written. Falls back to relight()
    /// when the change reaches so far that updating cell by cell would cost more. `state`
    /// becomes this layout's (updated in place when every kept cell keeps its column).
    MrtResult update(const std::vector<Vec3>& direct, bool singleChannel, bool keepState,
                     const std::vector<std::uint8_t>* litCells, const Change& change,
                     std::vector<Vec3> indirect, WarmState& state) const;

    /// Arithmetic and memory traffic of one relight with `iterations` bounce iterations:
    /// floating-point operations (a multiply-add counts 2) and bytes read or written (operators
    /// once per use, per-vertex data in and out, the float working copies).
    struct Work {
        double project = 0, propagate = 0, reconstruct = 0; ///< flops per stage
        double bytes = 0;
        double operatorBytes = 0; ///< size of all float operators (what should stay in cache)
        double flops() const { return project + propagate + reconstruct; }
    };
    Work work(int iterations) const;

private:
    /// One variant's operators for one colour channel (grey variants have one for all three),
    /// stacked so that each stage is one matrix product over all its cells. With S open sides
    /// and field size f, the state of a cell is x = [w; c_E1; ...; c_ES] (k + f S numbers): its
    /// coefficients and the fields it received. It sends s = s0 + X c (+ what it carries on),
    /// where s0 = Q e_d + G P e_d is what it sends before any light arrives.
    struct Channel {
        /// [P; Q + G P]: (k + f S) x n, e_d -> [w0; s0]; stored with paddedRows (use
        /// topRows(k + f S)), as are receive and reconstruct
        Eigen::MatrixXf project;
        /// X = K + G J: f S x f S, incoming -> outgoing fields (+ the carry, at depth 1)
        Eigen::MatrixXf exchange;
        Eigen::MatrixXf receive;     ///< J = [J_E1 ... J_ES]: k x f S, incoming fields -> w - w0
        /// [R | Pin_E1 ...]: n x (k + f S), x -> indirect irradiance. Its products write all
        /// paddedRowCount(n) rows, so that their stores line up too: the first n are the
        /// vertices'.
        Eigen::MatrixXf reconstruct;
        /// reconstruct (its first k columns without exchange) packed in bfloat16, when
        /// MrtSettings::reconstruct asks for it; empty otherwise.
        Bf16Operator reconstructBf16;
        /// project (its first k rows without exchange) packed in bfloat16, when
        /// MrtSettings::project asks for it; empty otherwise.
        Bf16Operator projectBf16;
    };
public:
    /// One variant's composed operators (the same for every layout it appears in).
    struct VariantOperators {
        std::array<Channel, 3> channels;
        /// Pthrough between every two open sides, f S x f S (block (Y, E): light that entered
        /// through E leaves through Y untouched); empty without carry or with one open side,
        /// and at depth 1, where it is folded into each channel's exchange: there every link
        /// ends one cell away, so what is carried on is all that arrived, the very fields the
        /// exchange reads, and X c + C c is one product, (X + C) c, in place of two.
        Eigen::MatrixXf carry;
    };

private:
    /// The cells of one variant. Their state lives in column blocks per channel: column
    /// c * m + j is cell j's channel c.
    struct Group {
        std::shared_ptr<const PrecomputedModule> module;
        int k = 0;
        int vertices = 0;
        std::array<int, 4> slot{-1, -1, -1, -1}; ///< local side -> its index among open sides
        int openCount = 0;
        std::vector<int> cells;
        std::shared_ptr<const VariantOperators> ops;
        int channelOps = 3; ///< 1 for grey: one product covers all 3 m columns
    };
    /// Light leaving one cell's side arrives at another's: offsets of the f floats in the
    /// groups' state matrices (channel 0; add the channel's column block for the others).
    struct Link {
        int fromGroup = 0, toGroup = 0;
        int fromCell = 0, toCell = 0;     ///< index within the group
        int fromSlot = 0, toSlot = 0;     ///< open-side index
        int through = -1;                 ///< composed through operator, -1 for neighbours
        bool last = false;                ///< ends `depth` cells away: carried on from there
        /// Where the source's field is in its group's sent matrix (channel 0), and how far
        /// apart its channels are, in floats: the bounce loop reads it without looking up
        /// the group.
        int fromOffset = 0, fromChannelStride = 0;
    };

    /// Light carried along link `l`, for each of `channels` channels c: from[c] (its
    /// source's sent field) is added to to[c] and, when `also` is not null, to also[c] (what
    /// arrived at a link's end, carried on). The channel count is a template argument so
    /// that a link's fields stay in registers.
    template <int channels>
    void applyLink(const Link& l, const float* const* from, float* const* to,
                   float* const* also) const;
    /// Copies channels first ... first + channels - 1 of `cell`'s direct light into out[0],
    /// out[1], ... (float); bit c of the answer is set when out[c] is not all zero.
    int gatherDirect(const std::vector<Vec3>& direct, int cell, int first, int channels,
                     float* const* out) const;
    /// n rounded up to a multiple of 16: a column of that many floats is 64-byte aligned.
    static int paddedRowCount(int n) { return (n + 15) / 16 * 16; }
    /// m in float with its rows padded by zeros to paddedRowCount(rows): every column starts
    /// on 64 bytes. The operators stored so are used through topRows(rows).
    static Eigen::MatrixXf paddedRows(const Eigen::MatrixXd& m);
    /// out = the channel's reconstruction of the states xs (k + f S rows, k without
    /// exchange), in the precision the settings ask for: paddedRowCount(n) rows of which the
    /// first n are the cell's vertices.
    void reconstructProduct(const Channel& ch, int k, const Eigen::Ref<const Eigen::MatrixXf>& xs,
                            Eigen::Ref<Eigen::MatrixXf> out) const;
    /// out = the channel's projection of the direct light ed (one column per cell and
    /// channel) onto [w0; s0] (k rows without exchange), in the precision the settings ask
    /// for. The relight and update() both project through it, so they round alike.
    void projectProduct(const Channel& ch, int k, const Eigen::Ref<const Eigen::MatrixXf>& ed,
                        Eigen::Ref<Eigen::MatrixXf> out) const;
    /// Writes the indirect light of `cell`'s vertices into `out`: values[0..2] for three
    /// channels, values[0] into all three for one (grey); with `stream`, past the caches.
    void writeIndirect(std::vector<Vec3>& out, int cell, int channels,
                       const float* const* values, bool stream = false) const;
    /// Fills result.coefficients, directCoefficients and incomingFields from the groups'
    /// states x and projected direct light y0.
    void keepCellState(MrtResult& result, const std::vector<Eigen::MatrixXf>& y0,
                       const std::vector<Eigen::MatrixXf>& x, bool singleChannel) const;

    /// The links leaving cell `a` of the grid, walked outwards up to `depth` cells.
    static std::vector<WorldLink> walkLinks(const LevelGrid& grid, int a, int depth);

    const LevelMesh& m_mesh;
    MrtSettings m_settings;
    /// Slices of a group's cells, the unit of parallel work: each covers every channel of its
    /// cells, so that a vertex's record is read or written once and a link's operator meets
    /// all channels at once.
    struct CellTask {
        int group = 0;
        int begin = 0; ///< first cell (index within the group)
        int count = 0;
    };
    std::vector<CellTask> m_cellTasks;
    /// The tasks of worker thread p are [m_partBegin[p], m_partBegin[p + 1]) (planTasks).
    std::vector<std::size_t> m_partBegin;
    /// Levels from kThreadFrom cells run their stages on the worker threads (relight() says
    /// why); from kPartsFrom cells each thread has its own part of the level (planTasks), and
    /// only then does the bounce loop run on all threads.
    static constexpr std::size_t kThreadFrom = 16, kPartsFrom = 64;
    void planTasks(const std::vector<int>& rowOrder);
    /// Columns of a slice that one operator covers: `count` columns from `column` of the
    /// group's state matrices and from `scratch` of a slice's scratch matrices (column
    /// c * count + i: cell begin + i, channel c).
    struct Block {
        int op = 0;
        int column = 0;
        int scratch = 0;
        int count = 0;
    };
    struct Blocks {
        std::array<Block, 3> list;
        int size = 0;
        const Block* begin() const { return list.data(); }
        const Block* end() const { return list.data() + size; }
    };
    /// One block per channel; one for all channels when a grey group fits in one slice (then
    /// its product spans every column of the group, as wide as a product can be).
    Blocks blocks(const CellTask& t, int channels) const;
    int m_usedK = 0;
    int m_fieldSize = 0;
    std::shared_ptr<const InterfaceOperators> m_interfaces;
    std::vector<Eigen::MatrixXf> m_composed; ///< through operators per turn sequence, f x f
    std::vector<Group> m_groups;
    std::vector<std::pair<int, int>> m_cellSlot; ///< cell -> (group, index within group)
    /// All links, sorted by destination (group, cell, side): each cell pulls its own.
    std::vector<Link> m_links;
    /// m_links[m_linksInto[b + j] .. m_linksInto[b + j + 1]) end at cell j of the group whose
    /// first flat index is b = m_groupBase[group].
    std::vector<int> m_groupBase;
    std::vector<std::size_t> m_linksInto;
    int m_neighbourCount = 0;

    /// The per-group matrices a relight fills, kept for the next one: at 4 096 modules they
    /// are 15 MB, and allocated afresh each time glibc handed them out as new mappings,
    /// whose page faults and unmapping doubled the relight in a process whose heap had not
    /// grown to them (README, "Session 14"). Only one relight at a time uses them (the mutex,
    /// tried: a concurrent relight allocates its own).
    struct Scratch {
        std::vector<Eigen::MatrixXf> y0, x, otherFields;
        std::array<std::vector<Eigen::MatrixXf>, 2> sent;
        std::vector<double> change2, norm2;
    };
    mutable Scratch m_scratch;
    mutable std::mutex m_scratchMutex;
};

} // namespace mrt
