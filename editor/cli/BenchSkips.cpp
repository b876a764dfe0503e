// mrt bench: what each skip of the simulation plan saves, per sample level.
#include "BenchSkips.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/runtime/MrtSolver.h"
#include "mrt/runtime/Relighter.h"
#include "mrt/transport/CellVisibility.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <utility>

namespace mrt::cli {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// Median wall time of `body` over `repeats` runs, after one warm-up.
double timeOf(int repeats, const std::function<void()>& body) {
    body();
    std::vector<double> ms;
    for (int r = 0; r < repeats; ++r) {
        const auto t = Clock::now();
        body();
        ms.push_back(msSince(t));
    }
    return median(ms);
}

/// Medians of a and b, timed in alternation so that a drift of the machine's speed (or the
/// warm-up of one) does not land on one side.
std::pair<double, double> timeBoth(int repeats, const std::function<void()>& a,
                                   const std::function<void()>& b) {
    a();
    b();
    std::vector<double> msA, msB;
    for (int r = 0; r < repeats; ++r) {
        auto t = Clock::now();
        a();
        msA.push_back(msSince(t));
        t = Clock::now();
        b();
        msB.push_back(msSince(t));
    }
    return {median(msA), median(msB)};
}

double stageSum(const LevelLighting& l, std::initializer_list<const char*> stages) {
    double sum = 0;
    for (const char* s : stages)
        sum += l.stages.value(s, 0.0);
    return sum;
}

std::string bounceMode(const LevelLighting& l) {
    return l.plan.contains("bounce") ? l.plan["bounce"].value("mode", std::string()) : "";
}

} // namespace

std::vector<SkipSaving> measureSkips(const std::string& name, const Level& level,
                                     const std::string& cacheDir, int repeats) {
    std::vector<SkipSaving> out;
    RelightSettings local;
    local.cacheDir = cacheDir;
    RelightSettings whole = local;
    whole.localUpdate = false;
    auto add = [&](const char* skip, const char* exact, double with, double without) {
        out.push_back({name, skip, exact, with, without});
    };

    // Nothing changed: the last answer stands, against relighting from nothing.
    {
        Relighter r;
        (void)r.relight(level, local);
        const double same = timeOf(repeats, [&] { (void)r.relight(level, local); });
        const double fresh = timeOf(repeats, [&] {
            Relighter f;
            (void)f.relight(level, local);
        });
        add("nothing changed: the last answer", "exact", same, fresh);
    }
    if (level.lights.empty() || level.cells.empty())
        return out;

    // One light moved: the others' direct light kept; the GI updated where it changed.
    {
        Level moving = level;
        std::vector<double> directMs, localGi, wholeGi;
        for (const RelightSettings* s : {&local, &whole}) {
            Relighter r;
            std::shared_ptr<const LevelLighting> shown = *r.relight(moving, *s);
            for (int i = 0; i <= repeats; ++i) {
                moving.lights[0].position.x += (i % 2 ? -0.01 : 0.01);
                auto lit = r.relight(moving, *s);
                if (!lit)
                    break;
                shown = *lit; // held, as the editor holds what it shows
                if (i == 0)
                    continue;
                if (s == &local)
                    directMs.push_back(shown->stages.value("direct", 0.0));
                if (s == &local && bounceMode(*shown) != "local")
                    continue; // small levels run the whole loop anyway
                (s == &local ? localGi : wholeGi)
                    .push_back(stageSum(*shown, {"project", "propagate", "reconstruct"}));
            }
        }
        LevelMesh mesh(level, kDefaultResolution);
        RayScene scene(mesh);
        const double allLights = timeOf(repeats, [&] {
            (void)computeDirectIrradiance(mesh, scene, level.lights);
        });
        add("light moved: other lights' direct light kept", "exact", median(directMs), allLights);
        if (!localGi.empty())
            add("light moved: GI updated where it changed", "bounded", median(localGi),
                median(wholeGi));

        // Each light only on the cells a straight line from it reaches, against every vertex.
        CellVisibility visibility(mesh.grid());
        std::vector<std::vector<int>> reach;
        for (const Light& light : level.lights)
            reach.push_back(cellsLitBy(light, mesh.grid(), visibility, level.cellSize));
        const double reached = timeOf(repeats, [&] {
            for (std::size_t i = 0; i < level.lights.size(); ++i)
                (void)computeLightContribution(mesh, scene, level.lights[i], reach[i]);
        });
        add("direct light only where a light can reach", "exact", reached, allLights);

        // GI: columns without direct light not projected; one channel for grey.
        ModuleCache cache(cacheDir, [&] {
            PrecomputeSettings p;
            p.resolution = kDefaultResolution;
            p.cellSize = level.cellSize;
            return p;
        }());
        const MrtSolver solver(level, mesh, cache, MrtSettings{});
        const std::vector<Vec3> direct = computeDirectIrradiance(mesh, scene, level.lights);
        std::vector<std::uint8_t> lit(static_cast<std::size_t>(mesh.cellCount()), 0);
        for (int c = 0; c < mesh.cellCount(); ++c)
            for (int v = 0; v < mesh.cellVertexCount(c); ++v) {
                const Vec3& d = direct[static_cast<std::size_t>(mesh.cellFirstVertex(c) + v)];
                if (d.x != 0 || d.y != 0 || d.z != 0) {
                    lit[static_cast<std::size_t>(c)] = 1;
                    break;
                }
            }
        const auto [litOnly, everyCell] = timeBoth(
            repeats, [&] { (void)solver.relight(direct, false, false, &lit); },
            [&] { (void)solver.relight(direct, false, false); });
        add("GI: unlit cells not projected", "exact", litOnly, everyCell);
        bool grey = solver.allGrey();
        for (const Light& l : level.lights)
            grey = grey && l.intensity.x == l.intensity.y && l.intensity.y == l.intensity.z;
        if (grey) {
            const double one = timeOf(repeats, [&] { (void)solver.relight(direct, true, false, &lit); });
            add("GI: one channel for grey", "exact", one, litOnly);
        }
    }

    // A layout edit (a quarter turn of the middle cell): the layout followed, not rebuilt;
    // then the GI updated where it changed, against the whole bounce loop.
    if (level.cells.size() > 1) {
        std::vector<double> layoutMs, localMs, wholeMs, wholeLayoutMs;
        for (const RelightSettings* s : {&local, &whole}) {
            Level edited = level;
            Relighter r;
            std::shared_ptr<const LevelLighting> shown = *r.relight(edited, *s);
            for (int i = 0; i <= repeats; ++i) {
                Cell& c = edited.cells[edited.cells.size() / 2];
                c.rotation = (c.rotation + 90) % 360;
                const auto t = Clock::now();
                auto lit = r.relight(edited, *s);
                const double ms = msSince(t);
                if (!lit)
                    break;
                shown = *lit;
                if (i == 0)
                    continue;
                if (s == &local)
                    layoutMs.push_back(shown->stages.value("layout", 0.0));
                if (s == &local && bounceMode(*shown) != "local")
                    continue;
                (s == &local ? localMs : wholeMs).push_back(ms);
            }
        }
        Level edited = level;
        const double rebuilt = timeOf(repeats, [&] {
            LevelMesh mesh(edited, kDefaultResolution);
            RayScene scene(mesh);
            CellVisibility visibility(mesh.grid());
        });
        add("layout edit: mesh, scene, visibility followed", "exact", median(layoutMs), rebuilt);
        if (!localMs.empty())
            add("layout edit: GI updated where it changed", "bounded", median(localMs),
                median(wholeMs));
    }
    return out;
}

} // namespace mrt::cli
