// The Relighter's simulation plan: every skip is exact, and the one that is not (the local
// GI update after an edit) is held to the bounce loop's own accuracy. A relight after an edit
// equals a fresh relight of the edited level, and the plan says what ran.
#include "TestLevels.h"

#include "mrt/level/LevelIO.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/Relighter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <unistd.h>

using namespace mrt;
namespace fs = std::filesystem;

namespace {

/// The defaults at resolution 4; `local` false: every relight runs the whole bounce loop, so
/// every skip left is exact.
RelightSettings mrtSettings(bool local = false) {
    static const std::string dir = test::cacheDir("defaults-r4"); // cell size 4: the defaults
    RelightSettings s;
    s.resolution = 4;
    s.cacheDir = dir;
    s.localUpdate = local;
    return s;
}

/// Relight `level` with a fresh Relighter: the everything-on path.
std::shared_ptr<const LevelLighting> fresh(const Level& level, const RelightSettings& s) {
    Relighter r;
    return *r.relight(level, s);
}

} // namespace

TEST(Relighter, EditsGiveWhatAFreshRelightGives) {
    const RelightSettings s = mrtSettings();
    Level level = test::smallMaze();
    Relighter live;
    auto first = *live.relight(level, s);
    EXPECT_EQ(first->plan["layout"], "rebuilt");
    EXPECT_EQ(first->plan["direct"]["recomputed"], 2);

    // Move one light: only it is recomputed, the layout and solver are reused.
    level.lights[1].position.x += 0.37;
    auto moved = *live.relight(level, s);
    EXPECT_EQ(moved->plan["layout"], "reused");
    EXPECT_EQ(moved->plan["solver"], "reused");
    EXPECT_EQ(moved->plan["direct"]["recomputed"], 1);
    auto reference = fresh(level, s);
    EXPECT_EQ(moved->direct, reference->direct); // bit for bit
    EXPECT_LE(test::maxRelativeDifference(moved->indirect, reference->indirect), 1e-6);

    // Add a light and rotate a module: the layout is updated, the result is the fresh one.
    level.lights.push_back(test::pointLight({9.0, 2.0, 2.0}, {4, 4, 8}));
    level.cells[4].rotation = (level.cells[4].rotation + 90) % 360;
    auto edited = *live.relight(level, s);
    EXPECT_EQ(edited->plan["layout"], "updated");
    EXPECT_EQ(edited->plan["edit"]["cells_rewritten"], 1);
    reference = fresh(level, s);
    EXPECT_EQ(edited->direct, reference->direct);
    EXPECT_LE(test::maxRelativeDifference(edited->indirect, reference->indirect), 1e-6);
}

namespace {

/// Edits of every kind on a level with four lights, the answers held for 0, 1 or 2
/// edits (the editor shows one while the next is computed), so the Relighter updates its
/// current mesh, alternates between two, or builds a new one. Each answer against a fresh
/// relight: equal (1e-6) on the exact path; with the local GI update, direct light bit for bit
/// and indirect light as close to the converged answer as the whole bounce loop gets.
void checkRandomLayoutEdits(bool local) {
    const RelightSettings s = mrtSettings(local);
    RelightSettings converged = s;
    converged.localUpdate = false;
    converged.bounceTolerance = 1e-7;
    int localUpdates = 0;
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> kind(0, 4), turn(1, 3), type(0, kModuleTypeCount - 1);
    for (int hold = 0; hold < 3; ++hold) {
        // The local update runs on levels of 128 cells or more: 12 x 11 there, 4 x 3 else.
        const int w = local ? 12 : 4, d = local ? 11 : 3;
        Level level;
        for (int z = 0; z < d; ++z)
            for (int x = 0; x < w; ++x)
                level.cells.push_back(test::cell(x, z, kAllModuleTypes[type(rng)], 90 * turn(rng)));
        for (int i = 0; i < 4; ++i)
            level.lights.push_back(test::pointLight(
                {2.0 + 4 * i * (w / 4), 2.5, 2.0 + 3 * (i % 3) * (d / 3)}, {10.0 + i, 10, 12}));
        Relighter live;
        std::vector<std::shared_ptr<const LevelLighting>> held;
        int reusedLights = 0, updated = 0, partial = 0;
        for (int step = 0; step < 12; ++step) {
            auto any = [&] {
                return std::uniform_int_distribution<int>(
                    0, static_cast<int>(level.cells.size()) - 1)(rng);
            };
            const int k = kind(rng);
            const std::vector<Cell> before = level.cells;
            if (k == 0) {
                Cell& c = level.cells[any()];
                c.rotation = (c.rotation + 90) % 360;
            }
            else if (k == 1)
                level.cells[any()].module = kAllModuleTypes[type(rng)];
            else if (k == 2 && level.cells.size() > 6)
                level.cells.erase(level.cells.begin() + any());
            else if (k == 3)
                level.lights[step % 4].position.y = 1.0 + 0.1 * step;
            else
                level.cells.push_back(test::cell(w + step, 1, ModuleType::Cross, 0));
            auto lit = *live.relight(level, s);
            const std::string where = "hold " + std::to_string(hold) + " step " +
                                      std::to_string(step) + " edit " + std::to_string(k);
            auto reference = fresh(level, mrtSettings());
            ASSERT_EQ(lit->mesh->vertices().size(), reference->mesh->vertices().size()) << where;
            EXPECT_EQ(lit->direct, reference->direct) << where; // bit for bit
            if (!local) {
                EXPECT_LE(test::maxRelativeDifference(lit->indirect, reference->indirect), 1e-6) << where;
            } else {
                // The whole loop stops at its tolerance (1e-3 relative change) short of the
                // fixed point; the update continues from the last answer and leaves at most
                // 1e-4 of any cell's sent light untold. Both against the converged answer:
                // the update is never worse than the whole loop by more than that residual.
                const auto exact = fresh(level, converged);
                const double full = test::relativeRms(reference->indirect, exact->indirect);
                const double updatedRms = test::relativeRms(lit->indirect, exact->indirect);
                const std::string mode = lit->plan.contains("bounce")
                                             ? lit->plan["bounce"].value("mode", "")
                                             : "none";
                std::printf("%s: rms against converged: whole loop %.2e, updated %.2e (%s)\n",
                            where.c_str(), full, updatedRms, mode.c_str());
                EXPECT_LE(updatedRms, full + 1e-4) << where;
                EXPECT_LE(test::maxRelativeDifference(lit->indirect, exact->indirect),
                          test::maxRelativeDifference(reference->indirect, exact->indirect) + 1e-4)
                    << where;
                localUpdates += mode == "local";
                // Every edit after the first relight, on 128 cells or more, updates locally.
                if (step > 0 && mode != "none" && level.cells.size() >= 128)
                    EXPECT_EQ(mode, "local") << where;
            }
            // After the first relight a changed layout is always followed, never rebuilt:
            // some mesh is always free (three kept, at most two held).
            const char* expected =
                step == 0 ? "rebuilt" : (level.cells != before ? "updated" : "reused");
            EXPECT_EQ(lit->plan["layout"], expected) << where;
            updated += lit->plan["layout"] == "updated";
            const Json& direct = lit->plan["direct"];
            if (lit->plan["layout"] == "updated") {
                reusedLights += 4 - direct["recomputed"].get<int>() - direct["updated"].get<int>();
                // A light near the edit recomputed only some of its cells.
                partial += direct["updated"].get<int>() > 0 &&
                           direct["cells_computed"].get<int>() < direct["cells_lit"].get<int>();
            }
            held.push_back(lit);
            while (static_cast<int>(held.size()) > hold)
                held.erase(held.begin());
        }
        // Some edits were out of some lights' sight: their direct light was carried over;
        // near others, cells that cannot see the edit kept their values.
        EXPECT_GT(reusedLights, 0) << "hold " << hold;
        if (!local) // the exact path on 4 x 3 covers it; 12 x 11 may see none by chance
            EXPECT_GT(partial, 0) << "hold " << hold;
        EXPECT_GT(updated, 4) << "hold " << hold;
    }
    if (local)
        EXPECT_GE(localUpdates, 25);
}

} // namespace

TEST(Relighter, RandomLayoutEditsGiveWhatAFreshRelightGives) {
    checkRandomLayoutEdits(false);
}

TEST(Relighter, RandomLayoutEditsUpdatedLocallyStayWithinTheBounceTolerance) {
    checkRandomLayoutEdits(true);
}

TEST(Relighter, NothingChangedCostsNothing) {
    const RelightSettings s = mrtSettings();
    const Level level = test::smallMaze();
    Relighter live;
    auto a = *live.relight(level, s);
    auto b = *live.relight(level, s);
    EXPECT_EQ(b->plan["layout"], "reused");
    EXPECT_EQ(b->plan["direct"]["recomputed"], 0);
    ASSERT_EQ(b->plan["skipped"].size(), 1u);
    EXPECT_NE(b->plan["skipped"][0].get<std::string>().find("nothing changed"), std::string::npos);
    EXPECT_EQ(a->indirect, b->indirect);
    EXPECT_TRUE(b->stages.empty());
}

TEST(Relighter, GreyLevelsRunOneChannelExactly) {
    RelightSettings s = mrtSettings();
    Level level = test::smallMaze();
    level.materials.wall = {0.5, 0.5, 0.5};
    for (Light& l : level.lights)
        l.intensity = {12, 12, 12};
    Relighter live;
    auto grey = *live.relight(level, s);
    EXPECT_EQ(grey->plan["channels"], 1);
    EXPECT_FALSE(grey->plan["probes"].get<bool>());
    // The same level with one light a hair off grey runs three channels; the difference is
    // only that hair.
    level.lights[0].intensity.z = 12 * (1 + 1e-9);
    auto three = *live.relight(level, s);
    EXPECT_EQ(three->plan["channels"], 3);
    EXPECT_LE(test::maxRelativeDifference(grey->indirect, three->indirect), 1e-6);
}

TEST(Relighter, LightsOnlyTouchTheCellsTheyCanReach) {
    // Two sealed rooms: a light in the first reaches only its two cells.
    Level level = test::closedRoom(0.5);
    level.cells.push_back(test::cell(2, 0, ModuleType::DeadEnd, 90));
    level.cells.push_back(test::cell(3, 0, ModuleType::DeadEnd, 270));
    Relighter live;
    auto lit = *live.relight(level, mrtSettings());
    EXPECT_EQ(lit->plan["direct"]["cells_lit"], 2);
    EXPECT_EQ(lit->plan["direct"]["cells_total"], 4);
    const LevelMesh& mesh = *lit->mesh;
    for (int cell : {2, 3})
        for (int i = 0; i < mesh.cellVertexCount(cell); ++i)
            ASSERT_EQ(lit->direct[mesh.cellFirstVertex(cell) + i], Vec3{});
}

TEST(Relighter, ALayoutEditRecomposesOnlyThePairsNearIt) {
    // A 6x6 maze of crosses (every cell open): rotating one cell at depth 2 changes the pair
    // links of the cells within two steps of it only (at most 13), all others are reused.
    Level level = test::uniformLevel({}, 0.5);
    for (int z = 0; z < 6; ++z)
        for (int x = 0; x < 6; ++x)
            level.cells.push_back(test::cell(x, z, ModuleType::Cross, 0));
    level.lights.push_back(test::pointLight({10, 2, 10}, {20, 20, 20}));
    RelightSettings s = mrtSettings();
    s.depth = 2;
    Relighter live;
    auto first = *live.relight(level, s);
    const int firstRecomposed = first->plan["pairs"]["cells_recomposed"];
    EXPECT_LT(firstRecomposed, 36); // identical neighbourhoods share one walk
    // Turn the centre cell into a tee: its open sides change.
    Cell& centre = level.cells[2 * 6 + 2];
    centre.module = ModuleType::Tee;
    auto edited = *live.relight(level, s);
    const int recomposed = edited->plan["pairs"]["cells_recomposed"];
    const int reused = edited->plan["pairs"]["cells_reused"];
    EXPECT_EQ(recomposed + reused, 36);
    EXPECT_LE(recomposed, 13);
    EXPECT_GE(recomposed, 1);
    // The cross variant's operators were composed for the first layout; the tee is new.
    EXPECT_EQ(first->plan["variants"]["composed"], 1);
    EXPECT_EQ(edited->plan["variants"]["composed"], 1);
    EXPECT_EQ(edited->plan["variants"]["reused"], 1);
    // And the answer is the fresh one.
    auto reference = fresh(level, s);
    EXPECT_LE(test::maxRelativeDifference(edited->indirect, reference->indirect), 1e-6);
    EXPECT_EQ(edited->plan["pairs"]["neighbour_links"], reference->plan["pairs"]["neighbour_links"]);
    EXPECT_EQ(edited->plan["pairs"]["through_links"], reference->plan["pairs"]["through_links"]);
}

TEST(Relighter, ALocalUpdateComputesOnlyTheCellsTheEditReaches) {
    // maze16 (256 cells, 4 lights): a rotation and a moved light relight a few cells, not the
    // level; the answer stays as close to the converged one as the whole loop's.
    const auto loaded = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/maze16.json");
    ASSERT_TRUE(loaded) << loaded.error();
    Level level = *loaded;
    const RelightSettings s = mrtSettings(true);
    RelightSettings converged = mrtSettings();
    converged.bounceTolerance = 1e-7;
    Relighter live;
    auto first = *live.relight(level, s);
    EXPECT_EQ(first->plan["bounce"]["mode"], "full");
    const int cells = static_cast<int>(level.cells.size());
    auto check = [&](const char* what) {
        auto lit = *live.relight(level, s);
        const Json& bounce = lit->plan["bounce"];
        ASSERT_EQ(bounce["mode"], "local") << what;
        const int updated = bounce["update"]["cells_updated"].get<int>();
        EXPECT_GT(updated, 0) << what;
        std::printf("%s: %d of %d cells updated, %d cell updates in %d rounds\n", what, updated,
                    cells, bounce["update"]["cell_updates"].get<int>(), bounce["iterations"].get<int>());
        EXPECT_LT(updated, cells / 3) << what; // the change stays near where it happened
        const auto whole = fresh(level, mrtSettings());
        const auto exact = fresh(level, converged);
        EXPECT_EQ(lit->direct, whole->direct) << what;
        EXPECT_LE(test::relativeRms(lit->indirect, exact->indirect),
                  test::relativeRms(whole->indirect, exact->indirect) + 1e-4)
            << what;
    };
    Cell& middle = level.cells[level.cells.size() / 2];
    middle.rotation = (middle.rotation + 180) % 360;
    check("rotate");
    level.lights[0].position.x += 0.05;
    check("move a light");
}

TEST(Relighter, AnUndoCopiesOnlyTheCellsTheEditWrote) {
    // The editor holds the answer it shows. After an erase in the middle (every later cell
    // moves down one index) and its undo, the lent vectors are the first answer's, with the
    // same layout: only the cells the erase's relight wrote are copied, and the answer is
    // the one a fresh relight gives.
    const auto loaded = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/maze16.json");
    ASSERT_TRUE(loaded) << loaded.error();
    Level level = *loaded;
    const RelightSettings s = mrtSettings(true);
    Relighter live;
    auto shown = *live.relight(level, s);
    const std::size_t middle = level.cells.size() / 2;
    const Cell erased = level.cells[middle];
    level.cells.erase(level.cells.begin() + static_cast<long>(middle));
    shown = *live.relight(level, s);
    const int written = shown->plan["carried"]["cells_written"].get<int>();
    level.cells.insert(level.cells.begin() + static_cast<long>(middle), erased);
    shown = *live.relight(level, s);
    ASSERT_EQ(shown->plan["bounce"]["mode"], "local");
    const int copied = shown->plan["carried"]["cells_copied"].get<int>();
    EXPECT_LE(copied, written);
    EXPECT_LT(copied, static_cast<int>(level.cells.size()) / 4);
    auto whole = fresh(level, mrtSettings());
    EXPECT_EQ(shown->direct, whole->direct);
    EXPECT_LE(test::relativeRms(shown->indirect, whole->indirect), 1e-3);
}

// Probes for dynamic objects, while the editor holds the last answer: a light moved updates the
// other of two probe sets instead of building one, the new probes equal a fresh relight's, and
// an answer still held keeps its probes' values (a third set is built instead).
TEST(Relighter, AHeldAnswerKeepsItsProbesAndTheNextUpdatesTheOtherSet) {
    const RelightSettings s = mrtSettings();
    Level level = test::smallMaze();
    Object ball;
    ball.position = {1.5 * level.cellSize, 1.0, 0.5 * level.cellSize};
    level.objects.push_back(ball);
    auto probesDiffer = [](const LevelLighting& a, const LevelLighting& b) {
        const std::vector<float>&x = a.probes->shData(), &y = b.probes->shData();
        EXPECT_EQ(x.size(), y.size());
        double worst = 0, largest = 0;
        for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
            worst = std::max(worst, std::abs(double(x[i]) - y[i]));
            largest = std::max(largest, std::abs(double(y[i])));
        }
        return worst / largest;
    };
    Relighter live;
    auto last = *live.relight(level, s);
    ASSERT_TRUE(last->probes);
    EXPECT_TRUE(last->plan["probes_built"].get<bool>());
    for (int step = 1; step <= 4; ++step) {
        level.lights[0].position.x += 0.3; // stays inside the maze
        auto next = *live.relight(level, s);
        ASSERT_TRUE(next->probes);
        // Built for the first two answers; then the set nobody holds is updated.
        EXPECT_EQ(next->plan["probes_built"].get<bool>(), step == 1) << "step " << step;
        EXPECT_NE(next->probes.get(), last->probes.get());
        // The exact path: what a fresh relight gives, to float noise.
        EXPECT_LT(probesDiffer(*next, *fresh(level, s)), 1e-6) << "step " << step;
        last = next; // the editor drops the answer before the last
    }
    // Hold an answer through two more relights: its probes do not change.
    const auto kept = last;
    const std::vector<float> keptSh = kept->probes->shData();
    for (int step = 0; step < 2; ++step) {
        level.lights[0].position.x -= 0.3;
        last = *live.relight(level, s);
        EXPECT_EQ(last->plan["probes_built"].get<bool>(), step == 1) << "both sets held";
    }
    EXPECT_EQ(kept->probes->shData(), keptSh);
    EXPECT_GT(probesDiffer(*last, *kept), 1e-3); // the light did move
}

TEST(Relighter, ProbeDirectSettingChoosesHowProbesSeeDirectLight) {
    // "probe_direct" in a level's settings: read from JSON (a bad value names the key), and a
    // change rebuilds the probes with the new mode (and not the solver), matching LightProbes
    // built directly.
    auto parsed = relightSettingsFromJson(Json{{"probe_direct", "basis"}}, "level.json: settings",
                                          mrtSettings());
    ASSERT_TRUE(parsed) << parsed.error();
    EXPECT_EQ(parsed->probeDirect, "basis");
    const auto bad = relightSettingsFromJson(Json{{"probe_direct", "fast"}}, "level.json: settings");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error(), "level.json: settings.probe_direct: expected \"exact\" or \"basis\"");
    RelightSettings unknown = mrtSettings();
    unknown.probeDirect = "fast";
    Relighter refused;
    Level level = test::smallMaze();
    Object ball;
    ball.position = {1.5 * level.cellSize, 1.0, 0.5 * level.cellSize};
    level.objects.push_back(ball);
    const auto error = refused.relight(level, unknown);
    ASSERT_FALSE(error);
    EXPECT_EQ(error.error(), "unknown probe_direct \"fast\"");

    Relighter live;
    const auto exact = *live.relight(level, mrtSettings());
    const auto basis = *live.relight(level, *parsed);
    EXPECT_TRUE(basis->plan["probes_built"].get<bool>());
    EXPECT_EQ(basis->plan["solver"], "reused"); // only the probes depend on the setting
    // The same as probes built on their own in basis mode, bit for bit (same products).
    const LevelMesh mesh(level, 4);
    ModuleCache cache(mrtSettings().cacheDir, PrecomputeSettings{4, level.cellSize});
    const MrtSolver solver(level, mesh, cache, *mrtSettingsOf(*parsed));
    ProbeSettings ps;
    ps.direct = ProbeDirect::Basis;
    LightProbes own(level, mesh, cache, *mrtSettingsOf(*parsed), ps);
    own.update(solver.relight(basis->direct), basis->direct);
    EXPECT_EQ(own.shData(), basis->probes->shData());
    EXPECT_NE(exact->probes->shData(), basis->probes->shData());
}

TEST(Relighter, PrecisionSettingsChooseTheVertexProductsArithmetic) {
    // "reconstruct" and "project" in a level's settings: read from JSON (a bad value names
    // the key), and a change rebuilds the solver (its packed operators) and gives what a
    // solver built with the setting gives, bit for bit.
    struct Key {
        const char* name;
        std::string RelightSettings::*text;
        Precision MrtSettings::*precision;
    };
    for (const Key& key :
         {Key{"reconstruct", &RelightSettings::reconstruct, &MrtSettings::reconstruct},
          Key{"project", &RelightSettings::project, &MrtSettings::project}}) {
        SCOPED_TRACE(key.name);
        auto parsed = relightSettingsFromJson(Json{{key.name, "bf16"}}, "level.json: settings",
                                              mrtSettings());
        ASSERT_TRUE(parsed) << parsed.error();
        EXPECT_EQ((*parsed).*key.text, "bf16");
        EXPECT_EQ((*mrtSettingsOf(*parsed)).*key.precision, Precision::BFloat16);
        const auto bad = relightSettingsFromJson(Json{{key.name, "fp16"}}, "level.json: settings");
        ASSERT_FALSE(bad);
        EXPECT_EQ(bad.error(), std::string("level.json: settings.") + key.name +
                                   ": expected \"fp32\" or \"bf16\"");
        RelightSettings unknown = mrtSettings();
        unknown.*key.text = "fp16";
        Relighter refused;
        const Level level = test::smallMaze();
        const auto error = refused.relight(level, unknown);
        ASSERT_FALSE(error);
        EXPECT_EQ(error.error(), std::string("unknown ") + key.name + " precision \"fp16\"");

        Relighter live;
        const auto fp32 = *live.relight(level, mrtSettings());
        const auto bf16 = *live.relight(level, *parsed);
        EXPECT_EQ(bf16->plan["solver"], "rebuilt");
        const LevelMesh mesh(level, 4);
        ModuleCache cache(mrtSettings().cacheDir, PrecomputeSettings{4, level.cellSize});
        const MrtSolver solver(level, mesh, cache, *mrtSettingsOf(*parsed));
        const MrtResult own = solver.relight(bf16->direct);
        EXPECT_EQ(own.indirect, bf16->indirect);
        EXPECT_NE(fp32->indirect, bf16->indirect);
    }
}

