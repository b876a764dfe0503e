#include "mrt/runtime/Relighter.h"

#include "mrt/level/LevelIO.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/transport/CellVisibility.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"
#include "mrt/transport/ReferenceSolver.h"
#include "mrt/transport/TransferMatrix.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <type_traits>

namespace mrt {

namespace {

Result<int> readInt(const Json& json, const char* key, const std::string& context, int lo,
                    int hi, int fallback) {
    if (!json.contains(key))
        return fallback;
    const Json& v = json[key];
    if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
        return Error{context + "." + key + ": expected an integer in [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]"};
    return v.get<int>();
}

} // namespace

Result<RelightSettings> relightSettingsFromJson(const Json& json, const std::string& context,
                                                RelightSettings base) {
    if (!json.is_object())
        return Error{context + ": expected an object"};
    if (json.contains("method")) {
        const Json& m = json["method"];
        if (m == "reference")
            base.method = RelightMethod::Reference;
        else if (m == "mrt")
            base.method = RelightMethod::Mrt;
        else
            return Error{context + ".method: expected \"mrt\" or \"reference\""};
    }
    auto resolution = readInt(json, "resolution", context, 1, kMaxResolution, base.resolution);
    if (!resolution)
        return Error{resolution.error()};
    auto k = readInt(json, "k", context, 1, 1024, base.k);
    if (!k)
        return Error{k.error()};
    auto depth = readInt(json, "depth", context, 0, 4, base.depth);
    if (!depth)
        return Error{depth.error()};
    base.resolution = *resolution;
    base.k = *k;
    base.depth = *depth;
    if (json.contains("carry")) {
        if (!json["carry"].is_boolean())
            return Error{context + ".carry: expected true or false"};
        base.carry = json["carry"].get<bool>();
    }
    if (json.contains("basis")) {
        const Json& b = json["basis"];
        if (b != "hybrid" && b != "direct" && b != "indirect")
            return Error{context + ".basis: expected \"hybrid\", \"direct\" or \"indirect\""};
        base.basis = b.get<std::string>();
    }
    if (json.contains("tolerance")) {
        const Json& t = json["tolerance"];
        if (!t.is_number() || !(t.get<double>() > 0) || t.get<double>() > 0.5)
            return Error{context + ".tolerance: expected a number in (0, 0.5]"};
        base.tolerance = t.get<double>();
    }
    if (json.contains("bounce_tolerance")) {
        const Json& t = json["bounce_tolerance"];
        if (!t.is_number() || !(t.get<double>() > 0) || t.get<double>() > 0.5)
            return Error{context + ".bounce_tolerance: expected a number in (0, 0.5]"};
        base.bounceTolerance = t.get<double>();
    }
    if (json.contains("local_update")) {
        if (!json["local_update"].is_boolean())
            return Error{context + ".local_update: expected true or false"};
        base.localUpdate = json["local_update"].get<bool>();
    }
    if (json.contains("update_tolerance")) {
        const Json& t = json["update_tolerance"];
        if (!t.is_number() || !(t.get<double>() > 0) || t.get<double>() > 0.5)
            return Error{context + ".update_tolerance: expected a number in (0, 0.5]"};
        base.updateTolerance = t.get<double>();
    }
    if (json.contains("probe_direct")) {
        const Json& d = json["probe_direct"];
        if (!d.is_string() || !probeDirectFromName(d.get<std::string>()))
            return Error{context + ".probe_direct: expected \"exact\" or \"basis\""};
        base.probeDirect = d.get<std::string>();
    }
    // The per-vertex products' arithmetic: both keys take the same two names.
    for (auto [key, field] : {std::pair{"reconstruct", &RelightSettings::reconstruct},
                              std::pair{"project", &RelightSettings::project}}) {
        if (!json.contains(key))
            continue;
        const Json& r = json[key];
        if (!r.is_string() || !precisionFromName(r.get<std::string>()))
            return Error{context + "." + key + ": expected \"fp32\" or \"bf16\""};
        base.*field = r.get<std::string>();
    }
    return base;
}

Result<ProbeSettings> probeSettingsOf(const RelightSettings& settings) {
    const auto direct = probeDirectFromName(settings.probeDirect);
    if (!direct)
        return Error{"unknown probe_direct \"" + settings.probeDirect + "\""};
    ProbeSettings probes;
    probes.direct = *direct;
    return probes;
}

Result<MrtSettings> mrtSettingsOf(const RelightSettings& settings) {
    const auto basis = basisTypeFromName(settings.basis);
    if (!basis)
        return Error{"unknown basis \"" + settings.basis + "\""};
    MrtSettings mrt;
    for (auto [key, text, precision] :
         {std::tuple{"reconstruct", &settings.reconstruct, &mrt.reconstruct},
          std::tuple{"project", &settings.project, &mrt.project}}) {
        const auto parsed = precisionFromName(*text);
        if (!parsed)
            return Error{std::string("unknown ") + key + " precision \"" + *text + "\""};
        *precision = *parsed;
    }
    mrt.basis = *basis;
    mrt.k = settings.k;
    mrt.depth = settings.depth;
    mrt.carry = settings.carry;
    mrt.tolerance = settings.bounceTolerance;
    mrt.updateTolerance = settings.updateTolerance;
    return mrt;
}

namespace {

using Clock = std::chrono::steady_clock;

/// Levels with fewer cells relight the whole bounce loop after an edit (see its use).
constexpr std::size_t kLocalUpdateMinCells = 128;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// Appends the bytes of trivially copyable values: a cheap, exact key (compared whole, so
/// no hash collisions).
class KeyBuilder {
public:
    template <typename T> KeyBuilder& add(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        m_bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
        return *this;
    }
    KeyBuilder& add(const Vec3& v) { return add(v.x).add(v.y).add(v.z); }
    std::string take() { return std::move(m_bytes); }

private:
    std::string m_bytes;
};

/// Everything of the level that the mesh, ray scene and MRT operators depend on.
std::string layoutKey(const Level& level, int resolution) {
    KeyBuilder key;
    key.add(resolution).add(level.cellSize);
    for (const Cell& cell : level.cells) {
        const Materials a = cell.material.appliedTo(level.materials);
        key.add(cell.x).add(cell.z).add(cell.module).add(cell.rotation);
        key.add(a.floor).add(a.ceiling).add(a.wall);
    }
    return key.take();
}

/// Everything of the lights that direct light depends on.
std::string lightsKey(const std::vector<Light>& lights) {
    KeyBuilder key;
    for (const Light& l : lights)
        key.add(l.type).add(l.position).add(l.intensity).add(l.direction).add(l.innerAngle).add(
            l.outerAngle);
    return key.take();
}

bool sameLight(const Light& a, const Light& b) {
    return a.type == b.type && a.position == b.position && a.intensity == b.intensity &&
           (a.type == LightType::Point ||
            (a.direction == b.direction && a.innerAngle == b.innerAngle &&
             a.outerAngle == b.outerAngle));
}

/// Carry a light's contribution over a layout edit: valid when the cells holding it are
/// unchanged and none of them sees a changed position (then neither its lit cells nor any
/// ray to them changed). Renumbers the cells (`newOf`: previous index -> new, or -1).
bool carryOver(LightContribution& contribution, const Light& light, const LevelGrid& grid,
               const CellVisibility& visibility, double cellSize, const std::vector<int>& newOf) {
    const std::vector<int> holding = cellsHolding(light, grid, cellSize);
    if (holding.empty())
        return false; // lights every cell, the changed ones too
    const auto& recomputed = visibility.recomputed();
    for (int c : holding)
        if (std::binary_search(recomputed.begin(), recomputed.end(), c))
            return false;
    for (int c : contribution.cells)
        if (newOf[static_cast<std::size_t>(c)] < 0)
            return false;
    for (int& c : contribution.cells) // left as it was when it cannot be carried
        c = newOf[static_cast<std::size_t>(c)];
    return true;
}

bool greyLights(const std::vector<Light>& lights) {
    for (const Light& l : lights)
        if (l.intensity.x != l.intensity.y || l.intensity.y != l.intensity.z)
            return false;
    return true;
}

} // namespace

struct Relighter::State {
    /// Cached module operators, kept while resolution, cell size and folder stay the same.
    std::unique_ptr<ModuleCache> cache;
    /// Meshes with their ray scenes. A layout edit updates one in place, rewriting only the
    /// cells it changed: one no answer handed out still holds (the editor shows one answer
    /// while the next is computed, so two alternate); a fresh one when all are held.
    struct Layout {
        std::shared_ptr<LevelMesh> mesh;
        std::unique_ptr<RayScene> scene;
        std::string key; ///< layoutKey of what the mesh holds
    };
    std::vector<Layout> layouts;
    int current = -1; ///< index into layouts of the current layout's mesh
    std::string layout; ///< layoutKey of the current layout
    std::unique_ptr<CellVisibility> visibility;
    /// Direct light per light, for the current layout.
    std::vector<std::pair<Light, LightContribution>> lights;
    /// The MRT solver for the current layout and its settings, and the pair links by
    /// neighbourhood that survive layout edits.
    std::unique_ptr<MrtSolver> solver;
    MrtSolver::LinkCache links;
    /// Probes for the current solver, two sets as with the meshes: the editor holds the last
    /// answer (and its probes) while the next is computed, so a relight updates the other
    /// set, and builds one only when both are held.
    std::array<std::shared_ptr<LightProbes>, 2> probes;
    std::string probesKey; ///< the probe settings both sets were built with (probe_direct)
    std::string solverKey;
    /// The bounce loop's state after the last MRT answer (`warmFor`; compared, never
    /// dereferenced), where the next update() starts.
    MrtSolver::WarmState warm;
    const LevelLighting* warmFor = nullptr;
    std::string warmKey; ///< the settings it was computed with
    /// The last answer and what it was for.
    std::shared_ptr<const LevelLighting> last;
    std::string lastKey;
    /// What an answer's vectors hold, per cell of its layout: where the cell's vertices start
    /// (and the end), its grid position, and a stamp naming the relight that last wrote its
    /// values. Equal stamps at the same position mean equal values: a relight that does not
    /// write a cell keeps its values and stamp.
    struct Record {
        std::vector<int> first;
        std::vector<std::int64_t> at; ///< (x, z) packed, see packed()
        std::vector<std::uint64_t> stamps;
        std::uint64_t newest = 0; ///< the stamp of the relight that made it
    };
    static std::int64_t packed(int x, int z) {
        return (static_cast<std::int64_t>(x) << 32) ^ static_cast<std::uint32_t>(z);
    }
    /// Answers handed out before: one no caller holds any more lends its vectors to the next
    /// (a level's per-vertex vectors are megabytes; fresh ones cost page faults every edit),
    /// which copies only the cells whose values differ from the last answer's.
    struct Answer {
        std::shared_ptr<LevelLighting> lighting;
        Record record;
    };
    std::vector<Answer> answers;
    Record lastRecord; ///< of `last`
    std::uint64_t nextStamp = 1;

    /// An answer to fill and what its vectors hold: of those no caller holds, the newest
    /// (the fewest cells written since).
    std::pair<std::shared_ptr<LevelLighting>, Record> freshAnswer() {
        Answer* newest = nullptr;
        for (Answer& a : answers)
            if (a.lighting.use_count() == 1 &&
                (!newest || a.record.newest > newest->record.newest))
                newest = &a;
        if (Answer* a = newest) {
            {
                LevelLighting& l = *a->lighting;
                std::vector<Vec3> direct = std::move(l.direct), indirect = std::move(l.indirect);
                l = LevelLighting{};
                l.direct = std::move(direct);
                l.indirect = std::move(indirect);
                return {a->lighting, std::move(a->record)};
            }
        }
        auto a = std::make_shared<LevelLighting>();
        if (answers.size() < 3)
            answers.push_back({a, {}});
        return {a, {}};
    }
};

Relighter::Relighter() : m_state(std::make_unique<State>()) {}
Relighter::~Relighter() = default;

Result<std::shared_ptr<const LevelLighting>> Relighter::relight(const Level& level,
                                                                 const RelightSettings& settings) {
    const auto start = Clock::now();
    State& state = *m_state;
    const int resolution = settings.resolution > 0 ? settings.resolution : kDefaultResolution;
    if (Status s = checkLevelResolution(level, resolution, level.name, "settings.resolution"); !s)
        return Error{s.error()};
    const std::string dir = settings.cacheDir.empty() ? defaultCacheDirectory() : settings.cacheDir;
    const Result<MrtSettings> mrtSettings = mrtSettingsOf(settings);
    if (settings.method == RelightMethod::Mrt && !mrtSettings)
        return Error{mrtSettings.error()};
    const Result<ProbeSettings> probeSettings = probeSettingsOf(settings);
    if (settings.method == RelightMethod::Mrt && !probeSettings)
        return Error{probeSettings.error()};

    // Nothing changed: the last answer stands.
    const std::string layout = layoutKey(level, resolution);
    char settingsText[1024];
    std::snprintf(settingsText, sizeof settingsText, "%d %d %d %d %d %s %a %a %d %a %s %s %s",
                  static_cast<int>(settings.method), resolution, settings.k, settings.depth,
                  settings.carry ? 1 : 0, settings.basis.c_str(), settings.tolerance,
                  settings.bounceTolerance, settings.localUpdate ? 1 : 0,
                  settings.updateTolerance, settings.reconstruct.c_str(),
                  settings.project.c_str(), dir.c_str());
    // The probe settings are not the solver's: a change of them rebuilds only the probes.
    const std::string fullKey =
        layout + lightsKey(level.lights) + settingsText + " probes " + settings.probeDirect;
    if (state.last && state.lastKey == fullKey) {
        auto same = std::make_shared<LevelLighting>(*state.last);
        same->stages = Json::object();
        same->plan = {{"channels", state.last->plan.value("channels", 3)},
                      {"probes", !level.objects.empty()},
                      {"layout", "reused"},
                      {"direct", {{"lights", level.lights.size()}, {"recomputed", 0}}},
                      {"solver", "reused"},
                      {"skipped", {"everything: nothing changed since the last relight"}}};
        same->milliseconds = msSince(start);
        return std::shared_ptr<const LevelLighting>(same);
    }

    // The last answer: after an edit its vertex values are where this one starts, so it is
    // held until they are carried over. What of its mesh they need (cell offsets and
    // positions) is copied first: when no caller holds the answer, its mesh may be the one
    // updated in place below.
    std::shared_ptr<const LevelLighting> previous = std::move(state.last);
    // Answers no caller holds keep only their vectors (to lend): their meshes are free.
    for (State::Answer& a : state.answers)
        if (a.lighting.use_count() == 1)
            a.lighting->mesh.reset();
    std::vector<int> previousFirst;               // previous mesh: cell -> first vertex, + end
    std::vector<std::pair<int, int>> previousAt;  // previous mesh: cell -> grid position
    if (previous && previous->mesh) {
        const LevelMesh& pm = *previous->mesh;
        previousFirst.resize(static_cast<std::size_t>(pm.cellCount()) + 1);
        previousAt.resize(static_cast<std::size_t>(pm.cellCount()));
        for (int c = 0; c <= pm.cellCount(); ++c)
            previousFirst[static_cast<std::size_t>(c)] =
                c < pm.cellCount() ? pm.cellFirstVertex(c)
                                   : static_cast<int>(pm.vertices().size());
        for (int c = 0; c < pm.cellCount(); ++c)
            previousAt[static_cast<std::size_t>(c)] = {pm.grid().cellX(c), pm.grid().cellZ(c)};
        // Ours alone (held here and maybe in `answers`): release its mesh. The answer was
        // made non-const (freshAnswer) and no caller can see it any more.
        const long inAnswers = std::count_if(state.answers.begin(), state.answers.end(),
                                             [&](const auto& a) { return a.lighting == previous; });
        if (previous.use_count() == 1 + inAnswers)
            const_cast<LevelLighting&>(*previous).mesh.reset();
    }
    auto [lighting, lent] = state.freshAnswer();
    lighting->method = settings.method;
    Json skipped = Json::array();

    // Layout: mesh, ray scene and visibility. Unchanged: reused; edited: updated where the
    // edit changed cells; new resolution or cell size: built.
    auto t = Clock::now();
    const bool layoutChanged = state.current < 0 || state.layout != layout;
    std::vector<int> newOf; // previous layout's cell -> its index now, -1 where changed
    std::vector<int> kept;  // cell -> its index in the previous layout, -1 where changed
    bool incremental = false;
    int rewrittenCells = 0, droppedCells = 0; // new or changed now; gone or changed since
    if (layoutChanged) {
        const LevelMesh* previousMesh =
            state.current >= 0 ? state.layouts[state.current].mesh.get() : nullptr;
        incremental = previousMesh && previousMesh->resolution() == resolution &&
                      previousMesh->cellSize() == level.cellSize;
        if (incremental) {
            kept = previousMesh->unchangedCells(level);
            newOf.assign(static_cast<std::size_t>(previousMesh->cellCount()), -1);
            for (std::size_t c = 0; c < kept.size(); ++c)
                if (kept[c] >= 0)
                    newOf[static_cast<std::size_t>(kept[c])] = static_cast<int>(c);
            rewrittenCells = static_cast<int>(std::count(kept.begin(), kept.end(), -1));
            droppedCells = static_cast<int>(std::count(newOf.begin(), newOf.end(), -1));
        }
        // A mesh no answer holds: one that already holds this layout (an undo goes back to
        // the layout before), else the current one (its diff is the smallest), else any.
        int slot = -1;
        for (int pass = 0; pass < 3 && slot < 0; ++pass)
            for (int i = 0; i < static_cast<int>(state.layouts.size()); ++i) {
                const auto& m = state.layouts[i].mesh;
                if (m.use_count() != 1 || m->resolution() != resolution ||
                    m->cellSize() != level.cellSize ||
                    (pass == 0 && state.layouts[i].key != layout) ||
                    (pass == 1 && i != state.current))
                    continue;
                slot = i;
                break;
            }
        auto tMesh = Clock::now();
        if (slot >= 0) {
            State::Layout& l = state.layouts[slot];
            const std::vector<int> keptHere = l.mesh->update(level);
            lighting->stages["mesh"] = msSince(tMesh);
            tMesh = Clock::now();
            l.scene->update(*l.mesh, keptHere);
            lighting->stages["scene"] = msSince(tMesh);
        } else {
            State::Layout l;
            l.mesh = std::make_shared<LevelMesh>(level, resolution);
            lighting->stages["mesh"] = msSince(tMesh);
            tMesh = Clock::now();
            l.scene = std::make_unique<RayScene>(*l.mesh);
            lighting->stages["scene"] = msSince(tMesh);
            // Keep at most three: the current one, the one shown, one spare.
            slot = static_cast<int>(state.layouts.size());
            if (slot >= 3) {
                for (int i = 0; i < slot; ++i)
                    if (i != state.current) {
                        slot = i;
                        break;
                    }
                state.layouts[slot] = std::move(l);
            } else {
                state.layouts.push_back(std::move(l));
            }
        }
        state.current = slot;
        state.layouts[slot].key = layout;
        state.layout = layout;
        tMesh = Clock::now();
        const LevelGrid& grid = state.layouts[slot].mesh->grid();
        if (incremental)
            state.visibility = std::make_unique<CellVisibility>(grid, *state.visibility, kept);
        else
            state.visibility = std::make_unique<CellVisibility>(grid);
        lighting->stages["visibility"] = msSince(tMesh);
        state.solver.reset();
    } else {
        skipped.push_back("layout: unchanged, mesh and ray scene reused");
    }
    const State::Layout& current = state.layouts[state.current];
    const LevelMesh& mesh = *current.mesh;
    const RayScene& scene = *current.scene;
    lighting->mesh = current.mesh;
    lighting->stages["layout"] = msSince(t);

    // Direct light, one light at a time on the cells it can reach; unchanged lights reuse
    // their contribution, also across a layout edit that none of their rays can see.
    t = Clock::now();
    std::vector<std::pair<Light, LightContribution>> contributions;
    int recomputed = 0, updated = 0, litCells = 0, computedCells = 0, summedCells = 0;
    const std::size_t cellCount = static_cast<std::size_t>(mesh.cellCount());
    if (layoutChanged && !incremental)
        state.lights.clear();
    // After an edit, a cell keeps a light's values when it is unchanged and sees no changed
    // position: no ray from it can pass where the layout changed.
    std::vector<int> unchangedOf; // cell -> previous index where that holds, else -1
    if (incremental) {
        unchangedOf = kept;
        for (int c : state.visibility->recomputed())
            unchangedOf[static_cast<std::size_t>(c)] = -1;
    }
    // For carrying the last answer's sums over: the lights kept must keep their order, and
    // the cells each changed light touched (now; and in the previous layout) are summed again.
    std::vector<int> order(state.lights.size()); // state.lights entry -> its previous position
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = static_cast<int>(i);
    bool lightsInOrder = true;
    int lastKept = -1;
    auto keepOrder = [&](std::size_t entry) {
        lightsInOrder = lightsInOrder && order[entry] > lastKept;
        lastKept = order[entry];
        order.erase(order.begin() + static_cast<long>(entry));
    };
    std::vector<std::pair<std::vector<int>, std::vector<int>>> touchedCells;
    for (const Light& light : level.lights) {
        auto it = std::find_if(state.lights.begin(), state.lights.end(),
                               [&](const auto& e) { return sameLight(e.first, light); });
        const bool same = it != state.lights.end();
        const std::size_t entry = static_cast<std::size_t>(it - state.lights.begin());
        if (same && (!layoutChanged || carryOver(it->second, light, mesh.grid(),
                                                 *state.visibility, mesh.cellSize(), newOf))) {
            contributions.push_back(std::move(*it));
            state.lights.erase(it);
            keepOrder(entry);
        } else {
            const std::vector<int> cells =
                cellsLitBy(light, mesh.grid(), *state.visibility, mesh.cellSize());
            // The layout changed near it: only the cells that may see the change. (A light in
            // no cell sends rays in from outside the grid, which cell visibility does not
            // bound: it is traced everywhere again.)
            if (same && !cellsHolding(light, mesh.grid(), mesh.cellSize()).empty()) {
                std::vector<int> previousOf(cells.size());
                for (std::size_t c = 0; c < cells.size(); ++c)
                    previousOf[c] = unchangedOf[static_cast<std::size_t>(cells[c])];
                int computed = 0;
                contributions.emplace_back(light,
                                           updateLightContribution(mesh, scene, light, cells,
                                                                   it->second, previousOf,
                                                                   &computed));
                computedCells += computed;
                ++updated;
                // Touched: the cells computed, and those its reach gained or lost.
                std::vector<char> had(cellCount, 0), has(cellCount, 0);
                for (int p : it->second.cells)
                    if (const int c = newOf[static_cast<std::size_t>(p)]; c >= 0)
                        had[static_cast<std::size_t>(c)] = 1;
                std::pair<std::vector<int>, std::vector<int>> touched;
                for (std::size_t c = 0; c < cells.size(); ++c) {
                    has[static_cast<std::size_t>(cells[c])] = 1;
                    if (previousOf[c] < 0 || !had[static_cast<std::size_t>(cells[c])])
                        touched.first.push_back(cells[c]);
                }
                for (int p : it->second.cells)
                    if (const int c = newOf[static_cast<std::size_t>(p)];
                        c >= 0 && !has[static_cast<std::size_t>(c)])
                        touched.first.push_back(c);
                touchedCells.push_back(std::move(touched));
                state.lights.erase(it);
                keepOrder(entry);
            } else {
                contributions.emplace_back(light,
                                           computeLightContribution(mesh, scene, light, cells));
                computedCells += static_cast<int>(cells.size());
                ++recomputed;
                touchedCells.push_back({cells, {}});
            }
        }
        litCells += static_cast<int>(contributions.back().second.cells.size());
    }
    // Cells whose sum of lights may differ from the last answer's: new or changed cells, the
    // cells of lights computed again, added or gone, and those an update computed or a
    // light's reach gained or lost. Every other cell's sum has the same terms in the same
    // order, so the last answer's values are that sum bit for bit.
    std::vector<int> previousOfCell(cellCount); // cell -> its previous index, -1 when changed
    for (std::size_t c = 0; c < cellCount; ++c)
        previousOfCell[c] = incremental ? kept[c] : (layoutChanged ? -1 : static_cast<int>(c));
    std::vector<std::uint8_t> directChanged(cellCount, 0);
    for (std::size_t c = 0; c < cellCount; ++c)
        directChanged[c] = previousOfCell[c] < 0;
    auto markNew = [&](int c) { directChanged[static_cast<std::size_t>(c)] = 1; };
    auto markPrevious = [&](int p) { // a cell of the previous layout, where it is now
        const int c = layoutChanged ? (incremental ? newOf[static_cast<std::size_t>(p)] : -1) : p;
        if (c >= 0)
            markNew(c);
    };
    for (const auto& [light, contribution] : state.lights) // gone, moved or changed
        for (int p : contribution.cells)
            markPrevious(p);
    for (const auto& [cells, previousCells] : touchedCells) {
        for (int c : cells)
            markNew(c);
        for (int p : previousCells)
            markPrevious(p);
    }
    const bool carryDirect = previous && !previousFirst.empty() && lightsInOrder &&
                             previous->direct.size() ==
                                 static_cast<std::size_t>(previousFirst.back()) &&
                             (!layoutChanged || incremental);
    state.lights = std::move(contributions);
    // The lent vectors hold an older answer's values: a kept cell needs the last answer's
    // copied unless the lent ones are the same (same stamp at the same position and offset:
    // a cell no relight since wrote, or the layout an erase and its undo went back to).
    std::vector<std::uint8_t> lentValid(cellCount, 0);
    int copiedCells = 0;
    if (carryDirect && state.lastRecord.stamps.size() + 1 == previousFirst.size()) {
        std::vector<std::pair<std::int64_t, int>> lentAt; // position -> lent cell, sorted
        for (std::size_t c = 0; c < lent.at.size(); ++c)
            lentAt.emplace_back(lent.at[c], static_cast<int>(c));
        std::sort(lentAt.begin(), lentAt.end());
        for (std::size_t c = 0; c < cellCount; ++c) {
            const int p = previousOfCell[c];
            if (p < 0)
                continue;
            const std::int64_t at = State::packed(mesh.grid().cellX(static_cast<int>(c)),
                                                  mesh.grid().cellZ(static_cast<int>(c)));
            const auto it = std::lower_bound(lentAt.begin(), lentAt.end(), std::make_pair(at, -1));
            if (it == lentAt.end() || it->first != at)
                continue;
            const std::size_t l = static_cast<std::size_t>(it->second);
            lentValid[c] = lent.stamps[l] == state.lastRecord.stamps[static_cast<std::size_t>(p)] &&
                           lent.first[l] == mesh.cellFirstVertex(static_cast<int>(c)) &&
                           lent.first[l + 1] - lent.first[l] ==
                               mesh.cellVertexCount(static_cast<int>(c));
        }
    }
    // Copy the last answer's values of the kept cells the lent vectors lack (on the worker
    // threads: after an erase in the middle that is half the level).
    auto startFromPrevious = [&](const std::vector<Vec3>& from, std::vector<Vec3>& to,
                                 const std::vector<std::uint8_t>* written) {
        to.resize(mesh.vertices().size());
        std::vector<int> copy;
        for (std::size_t c = 0; c < cellCount; ++c)
            if (previousOfCell[c] >= 0 && !lentValid[c] && !(written && (*written)[c]))
                copy.push_back(static_cast<int>(c));
        copiedCells = std::max(copiedCells, static_cast<int>(copy.size()));
        auto body = [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const int c = copy[i];
                const int p = previousOfCell[static_cast<std::size_t>(c)];
                std::copy(from.begin() + previousFirst[static_cast<std::size_t>(p)],
                          from.begin() + previousFirst[static_cast<std::size_t>(p) + 1],
                          to.begin() + mesh.cellFirstVertex(c));
            }
        };
        if (copy.size() >= 64)
            parallelFor(copy.size(), 16, body);
        else
            body(0, copy.size());
    };
    std::vector<int> writtenCells; // cells this answer writes over the previous one's values
    if (carryDirect) {
        startFromPrevious(previous->direct, lighting->direct, &directChanged);
        for (std::size_t c = 0; c < cellCount; ++c)
            if (directChanged[c]) {
                writtenCells.push_back(static_cast<int>(c));
                std::fill_n(lighting->direct.begin() + mesh.cellFirstVertex(static_cast<int>(c)),
                            mesh.cellVertexCount(static_cast<int>(c)), Vec3{});
            }
        summedCells = static_cast<int>(writtenCells.size());
    } else {
        lighting->direct.assign(mesh.vertices().size(), Vec3{});
        std::fill(directChanged.begin(), directChanged.end(), 1);
        summedCells = static_cast<int>(cellCount);
    }
    for (const auto& [light, contribution] : state.lights)
        for (std::size_t i = 0; i < contribution.cells.size(); ++i) {
            const int cell = contribution.cells[i];
            if (!directChanged[static_cast<std::size_t>(cell)])
                continue;
            Vec3* d = lighting->direct.data() + mesh.cellFirstVertex(cell);
            const Vec3* v = contribution.values.data() + contribution.starts[i];
            for (int k = 0; k < mesh.cellVertexCount(cell); ++k)
                d[k] += v[k];
        }
    lighting->stages["direct"] = msSince(t);
    if (recomputed + updated < static_cast<int>(level.lights.size()))
        skipped.push_back("direct: " + std::to_string(level.lights.size() - recomputed - updated) +
                          " unchanged lights reused");
    if (updated > 0)
        skipped.push_back("direct: " + std::to_string(updated) +
                          " lights near the edit recomputed only in the cells that see it");
    if (!level.lights.empty() &&
        static_cast<std::size_t>(litCells) < level.lights.size() * cellCount)
        skipped.push_back("direct: cells no straight line reaches from a light");
    Json plan = {{"layout", !layoutChanged ? "reused" : (incremental ? "updated" : "rebuilt")},
                 {"direct",
                  {{"lights", level.lights.size()},
                   {"recomputed", recomputed},
                   {"updated", updated},
                   {"cells_computed", computedCells},
                   {"cells_summed", summedCells},
                   {"cells_lit", litCells},
                   {"cells_total", level.lights.size() * cellCount}}},
                 {"probes", !level.objects.empty()}};
    if (incremental)
        plan["edit"] = {{"cells_rewritten", rewrittenCells},
                        {"cells_dropped", droppedCells},
                        {"visibility_recomputed", state.visibility->recomputed().size()}};

    // The indirect light was written only in writtenCells (else everywhere); so was the
    // direct light, when it was carried over.
    bool wroteOnly = false;
    if (settings.method == RelightMethod::Reference) {
        state.warmFor = nullptr;
        t = Clock::now();
        TransferMatrix transfer(mesh, scene);
        lighting->stages["transfer"] = msSince(t);
        t = Clock::now();
        std::vector<Vec3> albedo;
        albedo.reserve(mesh.vertices().size());
        for (const auto& v : mesh.vertices())
            albedo.push_back(v.albedo);
        ReferenceSettings reference;
        reference.tolerance = settings.tolerance;
        lighting->indirect = solveReference(transfer, albedo, lighting->direct, reference).indirect;
        lighting->stages["solve"] = msSince(t);
        plan["channels"] = 3;
        plan["solver"] = "reference";
    } else {
        if (!state.cache || state.cache->directory() != dir ||
            state.cache->settings().resolution != resolution ||
            state.cache->settings().cellSize != level.cellSize) {
            PrecomputeSettings precompute;
            precompute.resolution = resolution;
            precompute.cellSize = level.cellSize;
            state.cache = std::make_unique<ModuleCache>(dir, precompute);
            state.solver.reset();
        }
        t = Clock::now();
        const MrtSettings& mrt = *mrtSettings;
        const std::string solverKey = settingsText;
        const bool solverRebuilt = !state.solver || state.solverKey != solverKey;
        const int recomposedBefore = state.links.recomposed, reusedBefore = state.links.reused;
        const int composedBefore = state.links.variantsComposed;
        const int variantsReusedBefore = state.links.variantsReused;
        if (solverRebuilt) {
            state.solver =
                std::make_unique<MrtSolver>(level, mesh, *state.cache, mrt, CacheLog{}, &state.links);
            state.solverKey = solverKey;
            state.probes = {};
        }
        if (state.probesKey != settings.probeDirect) {
            state.probes = {};
            state.probesKey = settings.probeDirect;
        }
        plan["pairs"] = {{"cells_recomposed", state.links.recomposed - recomposedBefore},
                         {"cells_reused", state.links.reused - reusedBefore},
                         {"neighbour_links", state.solver->neighbourLinks()},
                         {"through_links", state.solver->throughLinks()}};
        plan["variants"] = {{"composed", state.links.variantsComposed - composedBefore},
                            {"reused", state.links.variantsReused - variantsReusedBefore}};
        lighting->stages["operators"] = msSince(t);
        // Grey albedo and grey lights: one channel is exact.
        const bool single = state.solver->allGrey() && greyLights(level.lights);
        if (single)
            skipped.push_back("channels: grey albedo and grey lights, one channel computed");
        std::vector<std::uint8_t> lit(cellCount, 0); // cells some light reaches
        for (const auto& [light, contribution] : state.lights)
            for (int c : contribution.cells)
                lit[static_cast<std::size_t>(c)] = 1;
        // After an edit, start from the last answer's bounce-loop state and update only what
        // the change reaches; else relight the whole level.
        // Below 128 cells the whole loop takes a millisecond or two and an edit's light
        // reaches most of the level: updating cell by cell does not pay (bench, skips.csv).
        const bool local = settings.localUpdate && cellCount >= kLocalUpdateMinCells &&
                           carryDirect && state.warmFor == previous.get() &&
                           state.warmKey == solverKey &&
                           state.warm.channels == (single ? 1 : 3) &&
                           previous->indirect.size() == previous->direct.size();
        MrtResult result;
        if (local) {
            MrtSolver::Change change;
            change.previousOf = previousOfCell;
            change.directChanged = directChanged;
            for (std::size_t c = 0; c < cellCount; ++c)
                if (previousOfCell[c] < 0)
                    change.positions.emplace_back(mesh.grid().cellX(static_cast<int>(c)),
                                                  mesh.grid().cellZ(static_cast<int>(c)));
            for (std::size_t p = 0; p < newOf.size(); ++p)
                if (newOf[p] < 0)
                    change.positions.push_back(previousAt[p]);
            auto tCarry = Clock::now();
            startFromPrevious(previous->indirect, lighting->indirect, nullptr);
            lighting->stages["carry"] = msSince(tCarry);
            result = state.solver->update(lighting->direct, single, !level.objects.empty(), &lit,
                                          change, std::move(lighting->indirect), state.warm);
            if (!result.fellBack) {
                wroteOnly = true;
                writtenCells.insert(writtenCells.end(), result.updatedCells.begin(),
                                    result.updatedCells.end());
            }
        } else {
            result = state.solver->relight(lighting->direct, single, !level.objects.empty(), &lit,
                                           std::move(lighting->indirect), &state.warm);
        }
        state.warmFor = lighting.get();
        state.warmKey = solverKey;
        lighting->indirect = std::move(result.indirect);
        lighting->stages["project"] = result.timings.project;
        lighting->stages["propagate"] = result.timings.propagate;
        lighting->stages["reconstruct"] = result.timings.reconstruct;
        if (!level.objects.empty()) {
            // Probes light the dynamic objects; a result handed out keeps its own.
            t = Clock::now();
            auto& [probes, spare] = state.probes;
            if (probes && probes.use_count() > 1)
                std::swap(probes, spare);
            const bool build = !probes || probes.use_count() > 1;
            if (build) // a held set stays with its answer
                probes = std::make_shared<LightProbes>(level, mesh, *state.cache, mrt,
                                                       *probeSettings);
            probes->update(result, lighting->direct);
            lighting->probes = probes;
            lighting->stages["probes"] = msSince(t);
            plan["probe_count"] = probes->probeCount();
            plan["probes_built"] = build;
        }
        lighting->k = state.solver->usedK();
        lighting->depth = settings.depth;
        lighting->iterations = result.iterations;
        plan["channels"] = single ? 1 : 3;
        plan["solver"] = solverRebuilt ? "rebuilt" : "reused";
        plan["bounce"] = {{"iterations", result.iterations},
                          {"tolerance", settings.bounceTolerance},
                          {"converged", result.converged},
                          {"mode", !local ? "full" : (result.fellBack ? "fell_back" : "local")}};
        if (local)
            plan["bounce"]["update"] = {{"cells_updated", result.cellsUpdated},
                                        {"cell_updates", result.cellUpdates},
                                        {"rounds", result.iterations},
                                        {"tolerance", settings.updateTolerance}};
    }
    if (level.objects.empty())
        skipped.push_back("probes: no dynamic objects");
    plan["skipped"] = skipped;
    if (carryDirect)
        plan["carried"] = {{"cells_copied", copiedCells},
                           {"cells_written", static_cast<int>(writtenCells.size())},
                           {"all_written", !wroteOnly}};
    lighting->plan = plan;
    // What its vectors hold: the cells it wrote get a new stamp, the others keep theirs.
    const std::uint64_t stamp = state.nextStamp++;
    State::Record record;
    record.first.resize(cellCount + 1);
    record.at.resize(cellCount);
    record.stamps.assign(cellCount, stamp);
    record.newest = stamp;
    std::vector<std::uint8_t> wrote(cellCount, wroteOnly ? 0 : 1);
    for (int c : writtenCells)
        wrote[static_cast<std::size_t>(c)] = 1;
    for (std::size_t c = 0; c < cellCount; ++c) {
        record.first[c] = mesh.cellFirstVertex(static_cast<int>(c));
        record.at[c] = State::packed(mesh.grid().cellX(static_cast<int>(c)),
                                     mesh.grid().cellZ(static_cast<int>(c)));
        const int p = previousOfCell[c];
        if (!wrote[c] && p >= 0)
            record.stamps[c] = state.lastRecord.stamps[static_cast<std::size_t>(p)];
    }
    record.first[cellCount] = static_cast<int>(mesh.vertices().size());
    for (State::Answer& a : state.answers)
        if (a.lighting == lighting)
            a.record = record;
    state.lastRecord = std::move(record);
    lighting->milliseconds = msSince(start);
    state.last = lighting;
    state.lastKey = fullKey;
    return std::shared_ptr<const LevelLighting>(lighting);
}

} // namespace mrt
