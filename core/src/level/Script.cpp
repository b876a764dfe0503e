#include "mrt/level/Script.h"

#include "mrt/level/LevelIO.h"
#include "mrt/runtime/Relighter.h"
#include "mrt/util/AtomicFile.h"
#include "mrt/util/Text.h"

#include <cmath>
#include <limits>
#include <set>
#include <string_view>

namespace mrt {
namespace {

constexpr const char* kFormatName = "mrt-script";

/// Thrown inside the parser only, caught by parseScript: it turns into the returned Error,
/// so no exception leaves this file.
struct ParseFailure {
    std::string message;
};

std::string describe(const Json& j) {
    switch (j.type()) {
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return "integer " + j.dump();
    case Json::value_t::number_float: return "number " + j.dump();
    case Json::value_t::string: return "string " + j.dump();
    default: return j.type_name();
    }
}

/// Reads the members of one JSON object at `path`, remembering which keys were read so that
/// finish() can refuse the others (a misspelt key must not be silently ignored).
class ObjectReader {
public:
    ObjectReader(const Json& object, std::string path, const std::string& source)
        : m_object(object), m_path(std::move(path)), m_source(source) {
        if (!object.is_object())
            fail(m_path, "expected an object, got " + describe(object));
        m_used.insert("comment");
    }

    const std::string& path() const { return m_path; }
    std::string childPath(std::string_view key) const {
        return m_path.empty() ? std::string(key) : m_path + "." + std::string(key);
    }
    [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
        throw ParseFailure{m_source + ": " + oneLine((path.empty() ? "" : path + ": ") + problem)};
    }
    [[noreturn]] void failKey(std::string_view key, const std::string& problem) const {
        fail(childPath(key), problem);
    }

    bool has(const char* key) {
        m_used.insert(key);
        return m_object.contains(key);
    }
    const Json& raw(const char* key) {
        m_used.insert(key);
        auto it = m_object.find(key);
        if (it == m_object.end())
            failKey(key, "required key is missing");
        return *it;
    }

    int integer(const char* key) {
        const Json& j = raw(key);
        if (!j.is_number_integer() || j.get<std::int64_t>() < std::numeric_limits<int>::min() ||
            j.get<std::int64_t>() > std::numeric_limits<int>::max())
            failKey(key, "expected an integer, got " + describe(j));
        return j.get<int>();
    }
    int integer(const char* key, int fallback) { return has(key) ? integer(key) : fallback; }
    int count(const char* key) {
        const int v = integer(key);
        if (v < 0)
            failKey(key, "expected a count (0 or more), got " + std::to_string(v));
        return v;
    }

    double number(const char* key) {
        const Json& j = raw(key);
        if (!j.is_number() || !std::isfinite(j.get<double>()))
            failKey(key, "expected a finite number, got " + describe(j));
        return j.get<double>();
    }
    double nonNegative(const char* key) {
        const double v = number(key);
        if (v < 0)
            failKey(key, "expected a number of 0 or more, got " + Json(v).dump());
        return v;
    }

    bool boolean(const char* key, bool fallback) {
        if (!has(key))
            return fallback;
        const Json& j = raw(key);
        if (!j.is_boolean())
            failKey(key, "expected true or false, got " + describe(j));
        return j.get<bool>();
    }

    std::string string(const char* key) {
        const Json& j = raw(key);
        if (!j.is_string())
            failKey(key, "expected a string, got " + describe(j));
        return j.get<std::string>();
    }
    std::string nonEmptyString(const char* key) {
        std::string s = string(key);
        if (s.empty())
            failKey(key, "must not be empty");
        return s;
    }

    Vec3 vec3(const char* key) {
        const Json& j = raw(key);
        if (!j.is_array() || j.size() != 3)
            failKey(key, "expected an array of 3 numbers, got " + describe(j));
        Vec3 v;
        for (int i = 0; i < 3; ++i) {
            const Json& e = j[static_cast<std::size_t>(i)];
            if (!e.is_number() || !std::isfinite(e.get<double>()))
                fail(childPath(key) + "[" + std::to_string(i) + "]",
                     "expected a finite number, got " + describe(e));
            v[i] = e.get<double>();
        }
        return v;
    }

    CellCoord coord(const Json& j, const std::string& path) const {
        if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() ||
            !j[1].is_number_integer())
            fail(path, "expected a cell [x, z] of two integers, got " + j.dump());
        return {j[0].get<int>(), j[1].get<int>()};
    }
    CellCoord coord(const char* key) { return coord(raw(key), childPath(key)); }

    ModuleType module(const char* key) {
        const std::string name = string(key);
        if (std::optional<ModuleType> t = moduleTypeFromName(name))
            return *t;
        failKey(key, "unknown module \"" + name +
                         "\"; expected one of dead_end, corridor, corner, tee, cross");
    }

    int rotation(const char* key) {
        const int r = integer(key);
        if (!isValidRotation(r))
            failKey(key, "rotation " + std::to_string(r) + " is not one of 0, 90, 180, 270");
        return r;
    }

    SurfaceGroup group(const char* key) {
        const std::string name = string(key);
        for (SurfaceGroup g : {SurfaceGroup::Floor, SurfaceGroup::Ceiling, SurfaceGroup::Wall})
            if (name == surfaceGroupName(g))
                return g;
        failKey(key, "unknown surface \"" + name + "\"; expected floor, ceiling or wall");
    }

    /// Refuse keys nobody read.
    void finish() const {
        for (auto it = m_object.begin(); it != m_object.end(); ++it)
            if (!m_used.count(it.key()))
                failKey(it.key(), "unknown key for this step");
    }

private:
    const Json& m_object;
    std::string m_path;
    const std::string& m_source;
    std::set<std::string, std::less<>> m_used;
};

/// "x" and "z" of a step.
CellCoord cellOf(ObjectReader& r) {
    return {r.integer("x"), r.integer("z")};
}

std::optional<CellCoord> optionalCellOf(ObjectReader& r) {
    const bool hasX = r.has("x"), hasZ = r.has("z");
    if (hasX != hasZ)
        r.failKey(hasX ? "z" : "x", "required key is missing (give both x and z, or neither)");
    if (!hasX)
        return std::nullopt;
    return cellOf(r);
}

Light lightOf(ObjectReader& r, const std::string& source) {
    Result<Light> light = parseLight(r.raw("light"), source, r.childPath("light"));
    if (!light)
        throw ParseFailure{light.error()};
    return *light;
}

Object objectOf(ObjectReader& r, const std::string& source) {
    Result<Object> object = parseObject(r.raw("object"), source, r.childPath("object"));
    if (!object)
        throw ParseFailure{object.error()};
    return *object;
}

Command parseCommand(const std::string& op, ObjectReader& r, const std::string& source) {
    if (op == "paint") {
        PaintCells c;
        const Json& cells = r.raw("cells");
        if (!cells.is_array())
            r.failKey("cells", "expected an array of [x, z] cells, got " + describe(cells));
        for (std::size_t i = 0; i < cells.size(); ++i)
            c.cells.push_back(
                r.coord(cells[i], r.childPath("cells") + "[" + std::to_string(i) + "]"));
        c.erase = r.boolean("erase", false);
        return c;
    }
    if (op == "place") {
        const CellCoord at = cellOf(r);
        return PlaceModule{at.x, at.z, r.module("module"),
                           r.has("rotation") ? r.rotation("rotation") : 0};
    }
    if (op == "erase") {
        const CellCoord at = cellOf(r);
        return EraseCell{at.x, at.z, r.boolean("auto_tile", false)};
    }
    if (op == "rotate") {
        const CellCoord at = cellOf(r);
        return RotateCell{at.x, at.z, r.boolean("clockwise", true)};
    }
    if (op == "set_module") {
        const CellCoord at = cellOf(r);
        return SetModuleType{at.x, at.z, r.module("module")};
    }
    if (op == "add_light")
        return AddLight{lightOf(r, source)};
    if (op == "move_light")
        return MoveLight{r.count("index"), r.vec3("position")};
    if (op == "edit_light")
        return EditLight{r.count("index"), lightOf(r, source)};
    if (op == "remove_light")
        return RemoveLight{r.count("index")};
    if (op == "add_object")
        return AddObject{objectOf(r, source)};
    if (op == "move_object")
        return MoveObject{r.count("index"), r.vec3("position")};
    if (op == "edit_object")
        return EditObject{r.count("index"), objectOf(r, source)};
    if (op == "remove_object")
        return RemoveObject{r.count("index")};
    if (op == "set_material") {
        const SurfaceGroup group = r.group("group");
        std::optional<CellCoord> cell = optionalCellOf(r);
        if (!cell)
            return SetLevelMaterial{group, r.vec3("albedo")};
        if (r.raw("albedo").is_null())
            return SetCellMaterial{cell->x, cell->z, group, std::nullopt};
        return SetCellMaterial{cell->x, cell->z, group, r.vec3("albedo")};
    }
    if (op == "set_setting") {
        SetSetting c;
        c.key = r.nonEmptyString("key");
        if (r.boolean("remove", false)) {
            if (r.has("value"))
                r.failKey("value", "give a value or \"remove\": true, not both");
            return c;
        }
        c.value = r.raw("value");
        return c;
    }
    if (op == "rename")
        return RenameLevel{r.string("name")};
    r.failKey("do", "unknown step \"" + op +
                        "\"; expected paint, place, erase, rotate, set_module, add_light, "
                        "move_light, edit_light, remove_light, add_object, move_object, "
                        "edit_object, remove_object, set_material, set_setting, rename, undo, "
                        "redo, begin_group, end_group, cancel_group, relight, save or load");
}

template <typename Step> Step parseRepeat(ObjectReader& r) {
    Step s;
    s.all = r.boolean("all", false);
    if (r.has("count")) {
        if (s.all)
            r.failKey("count", "give a count or \"all\": true, not both");
        s.count = r.integer("count");
        if (s.count < 1)
            r.failKey("count", "expected 1 or more, got " + std::to_string(s.count));
    }
    return s;
}

decltype(ScriptStep::action) parseDo(const std::string& op, ObjectReader& r,
                                     const std::string& source) {
    if (op == "undo")
        return parseRepeat<UndoStep>(r);
    if (op == "redo")
        return parseRepeat<RedoStep>(r);
    if (op == "begin_group")
        return BeginGroupStep{r.has("name") ? r.string("name") : std::string()};
    if (op == "end_group")
        return EndGroupStep{};
    if (op == "cancel_group")
        return CancelGroupStep{};
    if (op == "relight") {
        RelightStep s;
        if (r.has("settings")) {
            s.settings = r.raw("settings");
            Result<RelightSettings> checked =
                relightSettingsFromJson(s.settings, source + ": " + r.childPath("settings"));
            if (!checked)
                throw ParseFailure{checked.error()};
        }
        return s;
    }
    if (op == "save")
        return SaveStep{r.nonEmptyString("path"), r.boolean("backup", false)};
    if (op == "load")
        return LoadStep{r.nonEmptyString("path")};
    return parseCommand(op, r, source);
}

SideSet sidesOf(ObjectReader& r, const char* key) {
    const Json& j = r.raw(key);
    if (!j.is_array())
        r.failKey(key, "expected an array of side names, got " + describe(j));
    SideSet out;
    for (std::size_t i = 0; i < j.size(); ++i) {
        bool found = false;
        for (Side side : kAllSides)
            if (j[i] == sideName(side)) {
                out.add(side);
                found = true;
            }
        if (!found)
            r.fail(r.childPath(key) + "[" + std::to_string(i) + "]",
                   "expected north, east, south or west, got " + j[i].dump());
    }
    return out;
}

decltype(ScriptStep::action) parseExpect(const std::string& what, ObjectReader& r) {
    if (what == "cell") {
        ExpectCell e;
        const CellCoord at = cellOf(r);
        e.x = at.x;
        e.z = at.z;
        if (r.has("module"))
            e.module = r.module("module");
        if (r.has("rotation"))
            e.rotation = r.rotation("rotation");
        if (r.has("open"))
            e.open = sidesOf(r, "open");
        return e;
    }
    if (what == "empty") {
        const CellCoord at = cellOf(r);
        return ExpectEmpty{at.x, at.z};
    }
    if (what == "count") {
        ExpectCount e;
        for (auto [key, slot] :
             {std::pair{"cells", &e.cells}, std::pair{"lights", &e.lights},
              std::pair{"objects", &e.objects}, std::pair{"warnings", &e.warnings}})
            if (r.has(key))
                *slot = r.count(key);
        if (!e.cells && !e.lights && !e.objects && !e.warnings)
            r.fail(r.path(), "a count expectation needs cells, lights, objects or warnings");
        return e;
    }
    if (what == "warning") {
        ExpectWarning e;
        if (r.has("contains"))
            e.contains = r.string("contains");
        if (r.has("kind")) {
            const std::string name = r.string("kind");
            for (WarningKind k : {WarningKind::LightEscapes, WarningKind::LightInWall,
                                  WarningKind::LightOutside, WarningKind::ObjectOutside})
                if (name == warningKindName(k))
                    e.kind = k;
            if (!e.kind)
                r.failKey("kind", "unknown warning kind \"" + name +
                                      "\"; expected light_escapes, light_in_wall, "
                                      "light_outside or object_outside");
        }
        e.present = r.boolean("present", true);
        return e;
    }
    if (what == "irradiance") {
        ExpectIrradiance e;
        const bool hasAt = r.has("at"), hasCell = r.has("cell");
        if (hasAt == hasCell)
            r.fail(r.path(), "give either \"at\" (a point on a surface) or \"cell\" ([x, z] or "
                             "\"all\")");
        if (hasAt) {
            e.at = r.vec3("at");
            e.normal = r.vec3("normal");
            if (length(e.normal) == 0)
                r.failKey("normal", "has zero length");
        } else {
            if (r.raw("cell") == "all")
                e.wholeLevel = true;
            else
                e.cell = r.coord("cell");
            if (r.has("surface"))
                e.surface = r.group("surface");
        }
        const std::string component = r.has("component") ? r.string("component") : "total";
        if (component == "direct")
            e.component = IrradianceComponent::Direct;
        else if (component == "indirect")
            e.component = IrradianceComponent::Indirect;
        else if (component != "total")
            r.failKey("component", "expected direct, indirect or total, got \"" + component + "\"");
        if (r.has("channel")) {
            const std::string channel = r.string("channel");
            if (channel == "r")
                e.channel = 0;
            else if (channel == "g")
                e.channel = 1;
            else if (channel == "b")
                e.channel = 2;
            else if (channel != "mean")
                r.failKey("channel", "expected r, g, b or mean, got \"" + channel + "\"");
        }
        if (r.has("value")) {
            e.value = r.number("value");
            if (!r.has("tolerance") && !r.has("absolute_tolerance"))
                r.fail(r.path(), "a value needs a tolerance (relative) or absolute_tolerance");
            if (r.has("tolerance"))
                e.tolerance = r.nonNegative("tolerance");
            if (r.has("absolute_tolerance"))
                e.absoluteTolerance = r.nonNegative("absolute_tolerance");
        }
        if (r.has("reference_tolerance"))
            e.referenceTolerance = r.nonNegative("reference_tolerance");
        if (!e.value && !e.referenceTolerance)
            r.fail(r.path(), "an irradiance expectation needs a value (with a tolerance) or a "
                             "reference_tolerance");
        return e;
    }
    if (what == "probe_irradiance") {
        // Light probes at a point (not on a surface): at, normal, channel, value with its
        // tolerances, reference_tolerance.
        ExpectIrradiance e;
        e.probe = true;
        e.at = r.vec3("at");
        e.normal = r.vec3("normal");
        if (length(e.normal) == 0)
            r.failKey("normal", "has zero length");
        if (r.has("channel")) {
            const std::string channel = r.string("channel");
            if (channel == "r")
                e.channel = 0;
            else if (channel == "g")
                e.channel = 1;
            else if (channel == "b")
                e.channel = 2;
            else if (channel != "mean")
                r.failKey("channel", "expected r, g, b or mean, got \"" + channel + "\"");
        }
        if (r.has("value")) {
            e.value = r.number("value");
            if (!r.has("tolerance") && !r.has("absolute_tolerance"))
                r.fail(r.path(), "a value needs a tolerance (relative) or absolute_tolerance");
            if (r.has("tolerance"))
                e.tolerance = r.nonNegative("tolerance");
            if (r.has("absolute_tolerance"))
                e.absoluteTolerance = r.nonNegative("absolute_tolerance");
        }
        if (r.has("reference_tolerance"))
            e.referenceTolerance = r.nonNegative("reference_tolerance");
        if (!e.value && !e.referenceTolerance)
            r.fail(r.path(), "a probe_irradiance expectation needs a value (with a tolerance) "
                             "or a reference_tolerance");
        return e;
    }
    if (what == "level_equals")
        return ExpectLevelEquals{r.nonEmptyString("path")};
    if (what == "light") {
        ExpectLight e;
        e.index = r.count("index");
        if (r.has("position"))
            e.position = r.vec3("position");
        if (r.has("intensity"))
            e.intensity = r.vec3("intensity");
        return e;
    }
    if (what == "object") {
        ExpectObject e;
        e.index = r.count("index");
        if (r.has("position"))
            e.position = r.vec3("position");
        if (r.has("radius"))
            e.radius = r.number("radius");
        return e;
    }
    if (what == "material") {
        ExpectMaterial e;
        e.group = r.group("group");
        e.cell = optionalCellOf(r);
        e.albedo = r.vec3("albedo");
        return e;
    }
    if (what == "setting") {
        ExpectSetting e;
        e.key = r.nonEmptyString("key");
        const bool present = r.boolean("present", true);
        if (present)
            e.value = r.raw("value");
        else if (r.has("value"))
            r.failKey("value", "give a value or \"present\": false, not both");
        return e;
    }
    if (what == "history") {
        ExpectHistory e;
        if (r.has("undo"))
            e.undo = r.count("undo");
        if (r.has("redo"))
            e.redo = r.count("redo");
        if (r.has("undo_name"))
            e.undoName = r.string("undo_name");
        if (r.has("redo_name"))
            e.redoName = r.string("redo_name");
        if (r.has("dirty"))
            e.dirty = r.boolean("dirty", false);
        return e;
    }
    r.failKey("expect", "unknown expectation \"" + what +
                            "\"; expected cell, empty, count, warning, irradiance, "
                            "level_equals, light, object, material, setting, history or "
                            "probe_irradiance");
}

ScriptStep parseStep(const Json& j, int index, const std::string& source) {
    ObjectReader r(j, "steps[" + std::to_string(index) + "]", source);
    ScriptStep step;
    step.index = index;
    const bool isDo = r.has("do"), isExpect = r.has("expect");
    if (isDo == isExpect)
        r.fail(r.path(), "a step needs exactly one of \"do\" or \"expect\"");
    if (isDo) {
        const std::string op = r.string("do");
        step.label = op;
        step.action = parseDo(op, r, source);
    } else {
        const std::string what = r.string("expect");
        step.label = "expect " + what;
        step.action = parseExpect(what, r);
    }
    r.finish();
    return step;
}

Script parseRoot(const Json& root, const std::string& source) {
    ObjectReader r(root, "", source);
    const std::string format = r.string("format");
    if (format != kFormatName)
        r.failKey("format", "not a script: expected \"" + std::string(kFormatName) + "\", got \"" +
                                format + "\"");
    const int version = r.integer("version");
    if (version > kScriptFormatVersion)
        r.failKey("version", "script version " + std::to_string(version) +
                                 " is newer than this build supports (up to " +
                                 std::to_string(kScriptFormatVersion) + ")");
    if (version < 1)
        r.failKey("version", "invalid script version " + std::to_string(version));
    Script script;
    script.path = source;
    if (r.has("level"))
        script.level = r.nonEmptyString("level");
    r.has("name"); // a free-form title, for people
    const Json& steps = r.raw("steps");
    if (!steps.is_array())
        r.failKey("steps", "expected an array, got " + describe(steps));
    for (std::size_t i = 0; i < steps.size(); ++i)
        script.steps.push_back(parseStep(steps[i], static_cast<int>(i), source));
    r.finish();
    return script;
}

} // namespace

Result<Script> parseScript(const std::string& text, const std::string& source) {
    Json root = Json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (root.is_discarded()) {
        // Reuse the level parser's located syntax errors: the JSON rules are the same.
        Result<Level> located = parseLevel(text, source);
        return Error{located ? source + ": invalid JSON" : located.error()};
    }
    try {
        return parseRoot(root, source);
    } catch (const ParseFailure& failure) {
        return Error{failure.message};
    }
}

Result<Script> loadScript(const std::string& path) {
    Result<std::string> text = readFile(path);
    if (!text)
        return Error{text.error()};
    return parseScript(*text, path);
}

} // namespace mrt
