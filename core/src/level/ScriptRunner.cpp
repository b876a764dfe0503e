#include "mrt/level/ScriptRunner.h"
#include "mrt/util/Text.h"

#include "mrt/level/LevelFiles.h"
#include "mrt/level/LevelIO.h"
#include "mrt/runtime/LightProbes.h"
#include "mrt/runtime/SurfaceQuery.h"
#include "mrt/transport/RadianceGather.h"
#include "mrt/transport/RayScene.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

namespace mrt {
namespace {

namespace fs = std::filesystem;

std::string num(double v) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.6g", v);
    return buffer;
}

std::string vecText(const Vec3& v) {
    // Appends, not a chain of +: GCC 12 warns falsely (-Wrestrict) on "(" + std::string.
    std::string out = "(";
    out += num(v.x);
    out += ", ";
    out += num(v.y);
    out += ", ";
    out += num(v.z);
    out += ")";
    return out;
}

std::string sidesText(SideSet sides) {
    std::string out;
    for (Side s : kAllSides)
        if (sides.has(s))
            out += std::string(out.empty() ? "" : ", ") + sideName(s);
    return out.empty() ? "none" : out;
}

std::string tileText(ModuleType module, int rotation) {
    return std::string(moduleTypeName(module)) + " rotation " + std::to_string(rotation);
}

const char* componentName(IrradianceComponent c) {
    switch (c) {
    case IrradianceComponent::Direct: return "direct";
    case IrradianceComponent::Indirect: return "indirect";
    case IrradianceComponent::Total: return "total";
    }
    return "?";
}

bool near(const Vec3& a, const Vec3& b) {
    // Script values are written literally: equal up to round-off of their decimal form.
    for (int i = 0; i < 3; ++i)
        if (std::abs(a[i] - b[i]) > 1e-9 * std::max(1.0, std::abs(b[i])))
            return false;
    return true;
}

} // namespace

/// State of one run of one script.
struct ScriptRunner::Run {
    ScriptRunner& self;
    const Script& script;
    fs::path scriptDir;
    fs::path outputDir;
    std::set<std::string> saved; ///< relative paths this run has written
    Json relightOverlay = Json::object();
    std::shared_ptr<const LevelLighting> lighting;
    std::uint64_t lightingCount = 0;
    bool lightingIsReference = false;
    std::shared_ptr<const LevelLighting> reference;
    std::uint64_t referenceCount = 0;
    std::shared_ptr<const LightProbes> probes; ///< MRT light probes, for probe_irradiance
    std::uint64_t probesCount = 0;

    LevelEditor& editor() { return self.m_editor; }
    const Level& level() { return self.m_editor.level(); }

    fs::path outputPath(const std::string& p) const {
        return fs::path(p).is_absolute() ? fs::path(p) : outputDir / p;
    }
    fs::path inputPath(const std::string& p) const {
        if (fs::path(p).is_absolute())
            return p;
        return saved.count(p) ? outputDir / p : scriptDir / p;
    }

    Result<RelightSettings> settings(bool forceReference) {
        Result<RelightSettings> base = relightSettingsFromJson(level().settings, "level settings");
        if (!base)
            return base;
        Result<RelightSettings> s =
            relightSettingsFromJson(relightOverlay, "relight settings", *base);
        if (s && forceReference)
            s->method = RelightMethod::Reference;
        return s;
    }

    Result<std::shared_ptr<const LevelLighting>> compute(bool forceReference) {
        if (level().cells.empty())
            return Error{"the level has no cells to light"};
        Result<RelightSettings> s = settings(forceReference);
        if (!s)
            return Error{s.error()};
        return self.m_relighter.relight(level(), *s);
    }

    /// Lighting of the level as it is now, with the current settings.
    Result<const LevelLighting*> current() {
        if (!lighting || lightingCount != editor().editCount()) {
            Result<std::shared_ptr<const LevelLighting>> lit = compute(false);
            if (!lit)
                return Error{lit.error()};
            lighting = *lit;
            lightingCount = editor().editCount();
            Result<RelightSettings> s = settings(false);
            lightingIsReference = s && s->method == RelightMethod::Reference;
        }
        return lighting.get();
    }

    /// The reference solve of the level as it is now.
    Result<const LevelLighting*> referenceLighting() {
        Result<const LevelLighting*> now = current();
        if (!now)
            return now;
        if (lightingIsReference)
            return *now;
        if (!reference || referenceCount != editor().editCount()) {
            Result<std::shared_ptr<const LevelLighting>> lit = compute(true);
            if (!lit)
                return Error{lit.error()};
            reference = *lit;
            referenceCount = editor().editCount();
        }
        return reference.get();
    }

    /// The irradiance an expectation reads, from `lit`, as one number (a channel or the mean).
    Result<double> read(const ExpectIrradiance& e, const LevelLighting& lit) {
        std::vector<Vec3> values;
        if (e.component == IrradianceComponent::Direct) {
            values = lit.direct;
        } else if (e.component == IrradianceComponent::Indirect) {
            values = lit.indirect;
        } else {
            values = lit.direct;
            for (std::size_t i = 0; i < values.size(); ++i)
                values[i] += lit.indirect[i];
        }
        Vec3 rgb;
        if (e.at) {
            Result<Vec3> v = surfaceValue(*lit.mesh, values, *e.at, e.normal);
            if (!v)
                return Error{v.error()};
            rgb = *v;
        } else if (e.wholeLevel) {
            double area = 0;
            for (std::size_t i = 0; i < values.size(); ++i) {
                const LevelVertex& v = lit.mesh->vertices()[i];
                if (e.surface && v.group != *e.surface)
                    continue;
                rgb += values[i] * v.area;
                area += v.area;
            }
            rgb = area > 0 ? rgb / area : Vec3{};
        } else {
            const int c = level().findCell(e.cell->x, e.cell->z);
            if (c < 0)
                return Error{"no cell at " + cellText(e.cell->x, e.cell->z)};
            rgb = cellMean(*lit.mesh, values, c, e.surface);
        }
        return e.channel < 0 ? mean(rgb) : rgb[e.channel];
    }

    /// `actual` against a probe expectation's value and tolerances (worded as for surfaces).
    Status checkValue(const ExpectIrradiance& e, double actual) const {
        const double allowed = e.tolerance * std::abs(*e.value) + e.absoluteTolerance;
        if (std::abs(actual - *e.value) <= allowed)
            return {};
        std::string tol = e.tolerance > 0 ? num(100 * e.tolerance) + "%" : "";
        if (e.absoluteTolerance > 0)
            tol += (tol.empty() ? "" : " + ") + num(e.absoluteTolerance) + " W/m^2";
        const std::string range = allowed > 0 ? " within " + tol + " (" +
                                                    num(*e.value - allowed) + " to " +
                                                    num(*e.value + allowed) + ")"
                                              : " exactly";
        return Error{where(e) + ": expected " + num(*e.value) + " W/m^2" + range + ", got " +
                     num(actual)};
    }

    /// Light probes of the level as it is now (MRT with the current settings).
    Result<const LightProbes*> currentProbes() {
        if (!probes || probesCount != editor().editCount()) {
            Result<RelightSettings> s = settings(false);
            if (!s)
                return Error{s.error()};
            Result<std::shared_ptr<const LightProbes>> lit = lightLevelProbes(level(), *s);
            if (!lit)
                return Error{lit.error()};
            probes = *lit;
            probesCount = editor().editCount();
        }
        return probes.get();
    }

    /// A probe_irradiance expectation: the probes, and/or the reference gathered there.
    Status expectProbe(const ExpectIrradiance& e) {
        Result<const LightProbes*> p = currentProbes();
        if (!p)
            return Error{"cannot light the level's probes: " + p.error()};
        const std::optional<Vec3> rgb = (*p)->irradiance(*e.at, e.normal);
        if (!rgb)
            return Error{vecText(*e.at) + " is outside every cell"};
        const double actual = e.channel < 0 ? mean(*rgb) : (*rgb)[e.channel];
        if (e.value)
            if (Status s = checkValue(e, actual); !s)
                return s;
        if (e.referenceTolerance) {
            Result<const LevelLighting*> ref = referenceLighting();
            if (!ref)
                return Error{"cannot run the reference solve: " + ref.error()};
            const LevelMesh& mesh = *(*ref)->mesh;
            std::vector<Vec3> radiosity(mesh.vertices().size());
            for (std::size_t i = 0; i < radiosity.size(); ++i)
                radiosity[i] =
                    mesh.vertices()[i].albedo * ((*ref)->direct[i] + (*ref)->indirect[i]);
            const RayScene scene(mesh);
            const Vec3 g = gatherIrradiance(mesh, scene, radiosity, *e.at, e.normal);
            const double expected = e.channel < 0 ? mean(g) : g[e.channel];
            const double allowed = *e.referenceTolerance * std::abs(expected);
            if (!(std::abs(actual - expected) <= allowed))
                return Error{where(e) + ": expected the reference value " + num(expected) +
                             " W/m^2 within " + num(100 * *e.referenceTolerance) + "%, got " +
                             num(actual) + " (off by " +
                             num(100 * std::abs(actual - expected) /
                                 std::max(std::abs(expected), 1e-300)) +
                             "%)"};
        }
        return {};
    }

    std::string where(const ExpectIrradiance& e) const {
        if (e.probe)
            return std::string("probe irradiance") +
                   (e.channel < 0 ? " (mean of RGB)"
                                  : std::string(" (") + "rgb"[e.channel] + ")") +
                   " at " + vecText(*e.at) + " facing " + vecText(e.normal);
        std::string s = std::string(componentName(e.component)) + " irradiance";
        s += e.channel < 0 ? " (mean of RGB)" : std::string(" (") + "rgb"[e.channel] + ")";
        if (e.at)
            return s + " at " + vecText(*e.at) + " facing " + vecText(e.normal);
        s += e.wholeLevel ? std::string(" of the whole level")
                          : " of cell " + cellText(e.cell->x, e.cell->z);
        return e.surface ? s + " (" + surfaceGroupName(*e.surface) + ")" : s + " (all surfaces)";
    }

    // ---- Steps: each returns an error message when the step fails ----------------------------

    Status operator()(const Command& c) {
        if (Status s = editor().apply(c); !s)
            return Error{commandName(c) + " refused: " + s.error()};
        return {};
    }

    Status operator()(const UndoStep& s) {
        for (int i = 0; s.all ? editor().canUndo() : i < s.count; ++i)
            if (!editor().undo())
                return Error{"asked to undo " + std::to_string(s.count) + " steps, only " +
                             std::to_string(i) + " could be undone"};
        return {};
    }

    Status operator()(const RedoStep& s) {
        for (int i = 0; s.all ? editor().canRedo() : i < s.count; ++i)
            if (!editor().redo())
                return Error{"asked to redo " + std::to_string(s.count) + " steps, only " +
                             std::to_string(i) + " could be redone"};
        return {};
    }

    Status operator()(const BeginGroupStep& s) {
        editor().beginGroup(s.name);
        return {};
    }

    Status operator()(const EndGroupStep&) {
        if (!editor().inGroup())
            return Error{"end_group without begin_group"};
        editor().endGroup();
        return {};
    }

    Status operator()(const CancelGroupStep&) {
        if (!editor().inGroup())
            return Error{"cancel_group without begin_group"};
        editor().cancelGroup();
        return {};
    }

    Status operator()(const RelightStep& s) {
        relightOverlay = s.settings;
        lighting.reset();
        probes.reset();
        Result<const LevelLighting*> lit = current();
        if (!lit)
            return Error{"relight failed: " + lit.error()};
        return {};
    }

    Status operator()(const SaveStep& s) {
        const fs::path path = outputPath(s.path);
        std::error_code ec;
        if (path.has_parent_path())
            fs::create_directories(path.parent_path(), ec);
        Status written = s.backup ? saveLevelWithBackup(level(), path.string())
                                  : saveLevel(level(), path.string());
        if (!written)
            return written;
        if (!fs::path(s.path).is_absolute()) {
            saved.insert(s.path);
            if (s.backup)
                saved.insert(backupPath(s.path));
        }
        editor().markClean();
        return {};
    }

    Status operator()(const LoadStep& s) {
        Result<Level> loaded = loadLevel(inputPath(s.path).string());
        if (!loaded)
            return Error{loaded.error()};
        editor().setLevel(std::move(*loaded));
        return {};
    }

    Status operator()(const ExpectCell& e) {
        const int index = level().findCell(e.x, e.z);
        if (index < 0)
            return Error{"cell " + cellText(e.x, e.z) + ": expected a cell, got none"};
        const Cell& cell = level().cells[static_cast<std::size_t>(index)];
        const bool moduleOk = !e.module || *e.module == cell.module;
        const bool rotationOk = !e.rotation || *e.rotation == cell.rotation;
        if (!moduleOk || !rotationOk) {
            std::string expected = e.module ? moduleTypeName(*e.module) : "any module";
            if (e.rotation)
                expected += " rotation " + std::to_string(*e.rotation);
            return Error{"cell " + cellText(e.x, e.z) + ": expected " + expected + ", got " +
                         tileText(cell.module, cell.rotation)};
        }
        const SideSet open = openSides(cell.module, cell.rotation);
        if (e.open && !(*e.open == open))
            return Error{"cell " + cellText(e.x, e.z) + ": expected open sides " +
                         sidesText(*e.open) + ", got " + sidesText(open) + " (" +
                         tileText(cell.module, cell.rotation) + ")"};
        return {};
    }

    Status operator()(const ExpectEmpty& e) {
        const int index = level().findCell(e.x, e.z);
        if (index >= 0) {
            const Cell& cell = level().cells[static_cast<std::size_t>(index)];
            return Error{"cell " + cellText(e.x, e.z) + ": expected no cell, got " +
                         tileText(cell.module, cell.rotation)};
        }
        return {};
    }

    Status operator()(const ExpectCount& e) {
        const auto check = [](const char* what, std::optional<int> expected,
                              std::size_t actual) -> Status {
            if (expected && static_cast<std::size_t>(*expected) != actual)
                return Error{std::string(what) + ": expected " + std::to_string(*expected) +
                             ", got " + std::to_string(actual)};
            return {};
        };
        if (Status s = check("cells", e.cells, level().cells.size()); !s)
            return s;
        if (Status s = check("lights", e.lights, level().lights.size()); !s)
            return s;
        if (Status s = check("objects", e.objects, level().objects.size()); !s)
            return s;
        if (e.warnings) {
            const std::vector<LevelWarning> warnings = levelWarnings(level());
            if (Status s = check("warnings", e.warnings, warnings.size()); !s) {
                std::string list;
                for (const LevelWarning& w : warnings)
                    list += "\n  " + w.message;
                return Error{s.error() + list};
            }
        }
        return {};
    }

    Status operator()(const ExpectWarning& e) {
        const std::vector<LevelWarning> warnings = levelWarnings(level());
        const LevelWarning* match = nullptr;
        for (const LevelWarning& w : warnings)
            if ((!e.kind || w.kind == *e.kind) && w.message.find(e.contains) != std::string::npos) {
                match = &w;
                break;
            }
        std::string what = "a warning";
        if (e.kind)
            what += std::string(" of kind ") + warningKindName(*e.kind);
        if (!e.contains.empty())
            what += " containing \"" + e.contains + "\"";
        if (e.present && !match) {
            std::string list;
            for (const LevelWarning& w : warnings)
                list += "\n  " + w.message;
            return Error{"expected " + what + ", got " +
                         (warnings.empty() ? std::string("no warnings") : "only:" + list)};
        }
        if (!e.present && match)
            return Error{"expected no " + what.substr(2) + ", got: " + match->message};
        return {};
    }

    Status operator()(const ExpectIrradiance& e) {
        if (e.probe)
            return expectProbe(e);
        Result<const LevelLighting*> lit = current();
        if (!lit)
            return Error{"cannot light the level: " + lit.error()};
        Result<double> actual = read(e, **lit);
        if (!actual)
            return Error{actual.error()};
        if (e.value) {
            const double allowed = e.tolerance * std::abs(*e.value) + e.absoluteTolerance;
            if (!(std::abs(*actual - *e.value) <= allowed)) {
                std::string tol = e.tolerance > 0 ? num(100 * e.tolerance) + "%" : "";
                if (e.absoluteTolerance > 0)
                    tol += (tol.empty() ? "" : " + ") + num(e.absoluteTolerance) + " W/m^2";
                const std::string range = allowed > 0
                                              ? " within " + tol + " (" + num(*e.value - allowed) +
                                                    " to " + num(*e.value + allowed) + ")"
                                              : " exactly";
                return Error{where(e) + ": expected " + num(*e.value) + " W/m^2" + range +
                             ", got " + num(*actual)};
            }
        }
        if (e.referenceTolerance) {
            Result<const LevelLighting*> ref = referenceLighting();
            if (!ref)
                return Error{"cannot run the reference solve: " + ref.error()};
            Result<double> expected = read(e, **ref);
            if (!expected)
                return Error{expected.error()};
            const double allowed = *e.referenceTolerance * std::abs(*expected);
            if (!(std::abs(*actual - *expected) <= allowed))
                return Error{where(e) + ": expected the reference value " + num(*expected) +
                             " W/m^2 within " + num(100 * *e.referenceTolerance) + "%, got " +
                             num(*actual) + " (off by " +
                             num(100 * std::abs(*actual - *expected) /
                                 std::max(std::abs(*expected), 1e-300)) +
                             "%)"};
        }
        return {};
    }

    Status operator()(const ExpectLevelEquals& e) {
        const fs::path path = inputPath(e.path);
        Result<Level> other = loadLevel(path.string());
        if (!other)
            return Error{other.error()};
        if (std::string d = levelDifference(level(), *other); !d.empty())
            return Error{"expected the level in " + path.string() +
                         ", got a different one; first difference (this level vs the file): " + d};
        return {};
    }

    Status operator()(const ExpectLight& e) {
        if (static_cast<std::size_t>(e.index) >= level().lights.size())
            return Error{"light " + std::to_string(e.index) + ": expected a light, the level has " +
                         std::to_string(level().lights.size())};
        const Light& light = level().lights[static_cast<std::size_t>(e.index)];
        if (e.position && !near(light.position, *e.position))
            return Error{"light " + std::to_string(e.index) + ": expected position " +
                         vecText(*e.position) + ", got " + vecText(light.position)};
        if (e.intensity && !near(light.intensity, *e.intensity))
            return Error{"light " + std::to_string(e.index) + ": expected intensity " +
                         vecText(*e.intensity) + ", got " + vecText(light.intensity)};
        return {};
    }

    Status operator()(const ExpectObject& e) {
        if (static_cast<std::size_t>(e.index) >= level().objects.size())
            return Error{"object " + std::to_string(e.index) +
                         ": expected an object, the level has " +
                         std::to_string(level().objects.size())};
        const Object& object = level().objects[static_cast<std::size_t>(e.index)];
        if (e.position && !near(object.position, *e.position))
            return Error{"object " + std::to_string(e.index) + ": expected position " +
                         vecText(*e.position) + ", got " + vecText(object.position)};
        if (e.radius && std::abs(object.radius - *e.radius) > 1e-9 * std::max(1.0, *e.radius))
            return Error{"object " + std::to_string(e.index) + ": expected radius " +
                         num(*e.radius) + ", got " + num(object.radius)};
        return {};
    }

    Status operator()(const ExpectMaterial& e) {
        Vec3 albedo = level().materials[e.group];
        std::string what = std::string("level-wide ") + surfaceGroupName(e.group) + " albedo";
        if (e.cell) {
            const int c = level().findCell(e.cell->x, e.cell->z);
            if (c < 0)
                return Error{"no cell at " + cellText(e.cell->x, e.cell->z)};
            albedo = level().albedo(c, e.group);
            what = std::string(surfaceGroupName(e.group)) + " albedo of cell " +
                   cellText(e.cell->x, e.cell->z);
        }
        if (!near(albedo, e.albedo))
            return Error{what + ": expected " + vecText(e.albedo) + ", got " + vecText(albedo)};
        return {};
    }

    Status operator()(const ExpectSetting& e) {
        const Json& settings = level().settings;
        const auto it = settings.find(e.key);
        if (!e.value) {
            if (it != settings.end())
                return Error{"setting " + e.key + ": expected none, got " + it->dump()};
            return {};
        }
        if (it == settings.end())
            return Error{"setting " + e.key + ": expected " + e.value->dump() + ", got none"};
        if (*it != *e.value)
            return Error{"setting " + e.key + ": expected " + e.value->dump() + ", got " +
                         it->dump()};
        return {};
    }

    Status operator()(const ExpectHistory& e) {
        const LevelEditor& ed = editor();
        if (e.undo && static_cast<std::size_t>(*e.undo) != ed.undoCount())
            return Error{"undo steps: expected " + std::to_string(*e.undo) + ", got " +
                         std::to_string(ed.undoCount())};
        if (e.redo && static_cast<std::size_t>(*e.redo) != ed.redoCount())
            return Error{"redo steps: expected " + std::to_string(*e.redo) + ", got " +
                         std::to_string(ed.redoCount())};
        if (e.undoName && *e.undoName != ed.undoName())
            return Error{"undo name: expected \"" + *e.undoName + "\", got \"" + ed.undoName() +
                         "\""};
        if (e.redoName && *e.redoName != ed.redoName())
            return Error{"redo name: expected \"" + *e.redoName + "\", got \"" + ed.redoName() +
                         "\""};
        if (e.dirty && *e.dirty != ed.dirty())
            return Error{std::string("dirty: expected ") + (*e.dirty ? "true" : "false") +
                         ", got " + (ed.dirty() ? "true" : "false")};
        return {};
    }
};

ScriptRunner::ScriptRunner(ScriptOptions options) : m_options(std::move(options)) {}
ScriptRunner::~ScriptRunner() = default;

ScriptOutcome ScriptRunner::run(const Script& script) {
    ScriptOutcome outcome;
    const fs::path scriptDir = fs::path(script.path).parent_path();
    Run run{*this,
            script,
            scriptDir.empty() ? fs::path(".") : scriptDir,
            m_options.outputDir.empty() ? (scriptDir.empty() ? fs::path(".") : scriptDir)
                                        : fs::path(m_options.outputDir),
            {},
            Json::object(),
            nullptr,
            0,
            false,
            nullptr,
            0,
            nullptr,
            0};
    std::error_code ec;
    fs::create_directories(run.outputDir, ec);

    Level start;
    if (script.level) {
        Result<Level> loaded = loadLevel(run.inputPath(*script.level).string());
        if (!loaded) {
            outcome.status = ScriptStatus::Invalid;
            outcome.message = script.path + ": level: " + loaded.error();
            return outcome;
        }
        start = std::move(*loaded);
    }
    m_editor.setLevel(std::move(start));

    for (const ScriptStep& step : script.steps) {
        Status s = std::visit(run, step.action);
        if (!s) {
            outcome.status = ScriptStatus::Failed;
            outcome.failedStep = step.index;
            outcome.message = script.path + ": steps[" + std::to_string(step.index) + "] (" +
                              step.label + "): " + s.error();
            return outcome;
        }
        ++outcome.stepsRun;
    }
    return outcome;
}

ScriptOutcome ScriptRunner::runFile(const std::string& path) {
    Result<Script> script = loadScript(path);
    if (!script) {
        ScriptOutcome outcome;
        outcome.status = ScriptStatus::Invalid;
        outcome.message = script.error();
        return outcome;
    }
    return run(*script);
}

} // namespace mrt
