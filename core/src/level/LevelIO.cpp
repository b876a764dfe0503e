#include "mrt/level/LevelIO.h"

#include "mrt/geometry/ModuleMesh.h"
#include "mrt/util/AtomicFile.h"
#include "mrt/util/Text.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <map>
#include <string_view>
#include <utility>
#include <vector>

namespace mrt {
namespace {

constexpr const char* kFormatName = "mrt-level";
constexpr std::int64_t kMaxCellCoordinate = 100000;
constexpr double kMaxCellSize = 1000.0;
constexpr std::array<SurfaceGroup, kSurfaceGroupCount> kAllSurfaceGroups = {
    SurfaceGroup::Floor, SurfaceGroup::Ceiling, SurfaceGroup::Wall};

// ---- Paths and messages ---------------------------------------------------------------------

std::string childPath(const std::string& parent, std::string_view key) {
    return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string indexPath(const std::string& parent, std::size_t index) {
    return parent + "[" + std::to_string(index) + "]";
}

/// A number for a message: "1" for whole numbers, else the shortest text that reads back exactly.
std::string formatNumber(double value) {
    if (!std::isfinite(value))
        return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
    if (value == std::trunc(value) && std::abs(value) < 1e15)
        return std::to_string(static_cast<std::int64_t>(value));
    return Json(value).dump();
}

/// What a wrong value is, for "expected X, got Y".
std::string describe(const Json& j) {
    switch (j.type()) {
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return "integer " + j.dump();
    // j.dump() keeps the ".0" of a whole float: "expected an integer, got number 90.0".
    case Json::value_t::number_float: return "number " + j.dump();
    default: return j.type_name();
    }
}

std::string moduleNameList() {
    std::string list;
    for (ModuleType type : kAllModuleTypes)
        list += std::string(list.empty() ? "" : ", ") + moduleTypeName(type);
    return list;
}

/// The members of `obj` whose keys are not in `known`, in file order.
Json unknownKeys(const Json& obj, std::initializer_list<std::string_view> known) {
    Json extra = Json::object();
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        bool isKnown = false;
        for (std::string_view k : known)
            isKnown = isKnown || it.key() == k;
        if (!isKnown)
            extra[it.key()] = it.value();
    }
    return extra;
}

/// The optional albedo of one group in a (const or mutable) override.
template <typename Override> auto& overrideSlot(Override& material, SurfaceGroup group) {
    return group == SurfaceGroup::Floor
               ? material.floor
               : (group == SurfaceGroup::Ceiling ? material.ceiling : material.wall);
}

// ---- Locating JSON syntax errors --------------------------------------------------------------

/// SAX pass that only tracks the JSON path, run again on text that failed to parse, so the
/// message can say where the error is (nlohmann refuses 1e999 at parse time, with no path).
class ErrorLocator : public nlohmann::json_sax<Json> {
public:
    std::string path;     ///< path of the value being read when the error occurred
    std::size_t byte = 0; ///< byte position reported by nlohmann
    int errorId = 0;      ///< nlohmann exception id, e.g. 406 for a number overflow
    std::string message;  ///< nlohmann's message without its "[json.exception...] " prefix
    std::string token;    ///< the last token read

    bool null() override { return valueDone(); }
    bool boolean(bool) override { return valueDone(); }
    bool number_integer(number_integer_t) override { return valueDone(); }
    bool number_unsigned(number_unsigned_t) override { return valueDone(); }
    bool number_float(number_float_t, const string_t&) override { return valueDone(); }
    bool string(string_t&) override { return valueDone(); }
    bool binary(binary_t&) override { return valueDone(); }
    bool start_object(std::size_t) override {
        m_frames.push_back({false, 0, {}});
        return true;
    }
    bool key(string_t& k) override {
        m_frames.back().key = k;
        return true;
    }
    bool end_object() override {
        m_frames.pop_back();
        return valueDone();
    }
    bool start_array(std::size_t) override {
        m_frames.push_back({true, 0, {}});
        return true;
    }
    bool end_array() override {
        m_frames.pop_back();
        return valueDone();
    }
    bool parse_error(std::size_t position, const std::string& lastToken,
                     const nlohmann::detail::exception& ex) override {
        for (const Frame& frame : m_frames) {
            if (frame.isArray)
                path = indexPath(path, frame.index);
            else if (!frame.key.empty())
                path = childPath(path, frame.key);
        }
        byte = position;
        errorId = ex.id;
        token = lastToken;
        message = ex.what();
        if (std::size_t end = message.find("] ");
            message.starts_with("[json.") && end != std::string::npos)
            message.erase(0, end + 2);
        return false;
    }

private:
    struct Frame {
        bool isArray;
        std::size_t index; ///< array: index of the next element
        std::string key;   ///< object: key of the value being read, if any
    };
    std::vector<Frame> m_frames;

    // After a complete value the error lies between members: name the container, not the key.
    bool valueDone() {
        if (m_frames.empty())
            return true;
        if (m_frames.back().isArray)
            ++m_frames.back().index;
        else
            m_frames.back().key.clear();
        return true;
    }
};

Error jsonSyntaxError(const std::string& text, const std::string& source) {
    ErrorLocator locator;
    Json::sax_parse(text, &locator);
    std::string where = locator.path.empty() ? "" : locator.path + ": ";
    // Out-of-range number: nlohmann refuses numbers too large for a double.
    if (locator.errorId == 406)
        return Error{source + ": " +
                     oneLine(where + "expected a finite number, got " + locator.token +
                             " (too large for a double)")};
    return Error{source + ": " +
                 oneLine(where + "invalid JSON at byte " + std::to_string(locator.byte) + ": " +
                         locator.message)};
}

// ---- Validation -------------------------------------------------------------------------------

/// Reads a parsed document into a Level; on the first problem it stops and keeps the message.
/// Every read function returns false after recording an error.
class LevelReader {
public:
    explicit LevelReader(const std::string& source) : m_source(source) {}

    bool readLevel(const Json& root, Level& level);
    bool readOneLight(const Json& j, const std::string& path, Light& light) {
        return readLight(j, path, light);
    }
    bool readOneObject(const Json& j, const std::string& path, Object& object) {
        return readObject(j, path, object);
    }
    Error takeError() { return std::move(m_error); }

private:
    const std::string& m_source;
    Error m_error;

    bool fail(const std::string& path, const std::string& problem) {
        m_error.message = m_source + ": " + oneLine((path.empty() ? "" : path + ": ") + problem);
        return false;
    }
    bool expected(const std::string& path, const char* what, const Json& got) {
        return fail(path, std::string("expected ") + what + ", got " + describe(got));
    }

    // Typed values at `path`.
    bool readValue(const Json& j, const std::string& path, std::string& out);
    bool readValue(const Json& j, const std::string& path, std::int64_t& out);
    bool readValue(const Json& j, const std::string& path, double& out);
    bool readValue(const Json& j, const std::string& path, Vec3& out);
    bool readAlbedo(const Json& j, const std::string& path, Vec3& out);
    bool expectObject(const Json& j, const std::string& path) {
        return j.is_object() || expected(path, "an object", j);
    }

    /// Read member `key` of `obj`; a missing key is an error.
    template <typename T>
    bool readRequired(const Json& obj, const std::string& parent, const char* key, T& out) {
        std::string path = childPath(parent, key);
        auto it = obj.find(key);
        if (it == obj.end())
            return fail(path, "required key is missing");
        return readValue(*it, path, out);
    }
    /// Read member `key` of `obj` if present; `out` keeps its default otherwise.
    template <typename T>
    bool readOptional(const Json& obj, const std::string& parent, const char* key, T& out) {
        auto it = obj.find(key);
        return it == obj.end() || readValue(*it, childPath(parent, key), out);
    }

    bool readHeader(const Json& root);
    bool readMaterials(const Json& j, const std::string& path, Materials& out, Json& extra);
    bool readMaterialOverride(const Json& j, const std::string& path, MaterialOverride& out);
    bool readCoordinate(const Json& cell, const std::string& path, const char* key, int& out);
    bool readCell(const Json& j, const std::string& path, Cell& cell);
    bool readLight(const Json& j, const std::string& path, Light& light);
    bool readObject(const Json& j, const std::string& path, Object& object);
    bool checkPosition(const std::string& path, const Vec3& position);
    bool readSettings(const Json& j, Level& level);
};

bool LevelReader::checkPosition(const std::string& path, const Vec3& position) {
    for (int i = 0; i < 3; ++i)
        if (std::abs(position[i]) > kMaxPositionMetres)
            return fail(indexPath(path, i), "coordinate " + formatNumber(position[i]) +
                                                " is out of range (at most " +
                                                formatNumber(kMaxPositionMetres) +
                                                " metres from 0)");
    return true;
}

bool LevelReader::readSettings(const Json& j, Level& level) {
    if (!expectObject(j, "settings"))
        return false;
    level.settings = j;
    // The tessellation decides the mesh size: refuse what would not fit before anything
    // allocates it. The other settings are checked where they are used (Relighter).
    int resolution = kDefaultResolution;
    if (auto it = j.find("resolution"); it != j.end()) {
        if (!it->is_number_integer() || it->get<std::int64_t>() < 1 ||
            it->get<std::int64_t>() > kMaxResolution)
            return fail("settings.resolution", "expected an integer in [1, " +
                                                   std::to_string(kMaxResolution) + "], got " +
                                                   describe(*it));
        resolution = it->get<int>();
    }
    if (Status s = checkLevelResolution(level, resolution, m_source, "settings.resolution"); !s) {
        m_error.message = s.error();
        return false;
    }
    return true;
}

bool LevelReader::readValue(const Json& j, const std::string& path, std::string& out) {
    if (!j.is_string())
        return expected(path, "a string", j);
    out = j.get<std::string>();
    return true;
}

bool LevelReader::readValue(const Json& j, const std::string& path, std::int64_t& out) {
    if (j.is_number_unsigned() &&
        j.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        return fail(path, "integer " + j.dump() + " is too large");
    if (!j.is_number_integer())
        return expected(path, "an integer", j);
    out = j.get<std::int64_t>();
    return true;
}

bool LevelReader::readValue(const Json& j, const std::string& path, double& out) {
    if (!j.is_number())
        return expected(path, "a number", j);
    double value = j.get<double>();
    if (!std::isfinite(value))
        return fail(path, "expected a finite number, got " + formatNumber(value));
    out = value;
    return true;
}

bool LevelReader::readValue(const Json& j, const std::string& path, Vec3& out) {
    if (!j.is_array())
        return expected(path, "an array of 3 numbers", j);
    if (j.size() != 3)
        return fail(path, "expected an array of 3 numbers, got " + std::to_string(j.size()) +
                              " elements");
    Vec3 value;
    for (int i = 0; i < 3; ++i)
        if (!readValue(j[static_cast<std::size_t>(i)], indexPath(path, i), value[i]))
            return false;
    out = value;
    return true;
}

bool LevelReader::readAlbedo(const Json& j, const std::string& path, Vec3& out) {
    Vec3 value;
    if (!readValue(j, path, value))
        return false;
    for (int i = 0; i < 3; ++i) {
        if (value[i] < 0)
            return fail(indexPath(path, i), "albedo " + formatNumber(value[i]) + " is negative");
        if (value[i] >= 1)
            return fail(indexPath(path, i),
                        "albedo " + formatNumber(value[i]) +
                            " must be below 1: a surface reflecting all the light it receives "
                            "breaks energy conservation");
    }
    out = value;
    return true;
}

bool LevelReader::readHeader(const Json& root) {
    std::string format;
    if (!readRequired(root, "", "format", format))
        return false;
    if (format != kFormatName)
        return fail("format", "not a level file: expected \"" + std::string(kFormatName) +
                                  "\", got \"" + format + "\"");

    std::int64_t version = 0;
    if (!readRequired(root, "", "version", version))
        return false;
    if (version > kLevelFormatVersion)
        return fail("version", "format version " + std::to_string(version) +
                                   " is newer than this build supports (up to version " +
                                   std::to_string(kLevelFormatVersion) +
                                   "); update mrt-editor to open it");
    if (version < 1)
        return fail("version",
                    "invalid format version " + std::to_string(version) + " (versions start at 1)");
    return true;
}

bool LevelReader::readMaterials(const Json& j, const std::string& path, Materials& out,
                                Json& extra) {
    if (!expectObject(j, path))
        return false;
    for (SurfaceGroup group : kAllSurfaceGroups) {
        const char* key = surfaceGroupName(group);
        if (auto it = j.find(key);
            it != j.end() && !readAlbedo(*it, childPath(path, key), out[group]))
            return false;
    }
    extra = unknownKeys(j, {"floor", "ceiling", "wall"});
    return true;
}

bool LevelReader::readMaterialOverride(const Json& j, const std::string& path,
                                       MaterialOverride& out) {
    if (!expectObject(j, path))
        return false;
    for (SurfaceGroup group : kAllSurfaceGroups) {
        const char* key = surfaceGroupName(group);
        auto it = j.find(key);
        if (it == j.end())
            continue;
        Vec3 albedo;
        if (!readAlbedo(*it, childPath(path, key), albedo))
            return false;
        overrideSlot(out, group) = albedo;
    }
    out.extra = unknownKeys(j, {"floor", "ceiling", "wall"});
    return true;
}

bool LevelReader::readCoordinate(const Json& cell, const std::string& path, const char* key,
                                 int& out) {
    std::int64_t value = 0;
    if (!readRequired(cell, path, key, value))
        return false;
    if (value < -kMaxCellCoordinate || value > kMaxCellCoordinate)
        return fail(childPath(path, key), "cell coordinate " + std::to_string(value) +
                                              " is out of range (at most " +
                                              std::to_string(kMaxCellCoordinate) + " from 0)");
    out = static_cast<int>(value);
    return true;
}

bool LevelReader::readCell(const Json& j, const std::string& path, Cell& cell) {
    if (!expectObject(j, path))
        return false;
    if (!readCoordinate(j, path, "x", cell.x) || !readCoordinate(j, path, "z", cell.z))
        return false;

    std::string module;
    if (!readRequired(j, path, "module", module))
        return false;
    std::optional<ModuleType> type = moduleTypeFromName(module);
    if (!type)
        return fail(childPath(path, "module"),
                    "unknown module \"" + module + "\"; expected one of " + moduleNameList());
    cell.module = *type;

    std::int64_t rotation = 0;
    if (!readOptional(j, path, "rotation", rotation))
        return false;
    if (rotation < 0 || rotation > 270 || !isValidRotation(static_cast<int>(rotation)))
        return fail(childPath(path, "rotation"),
                    "rotation " + std::to_string(rotation) + " is not one of 0, 90, 180, 270");
    cell.rotation = static_cast<int>(rotation);

    if (auto it = j.find("material"); it != j.end())
        if (!readMaterialOverride(*it, childPath(path, "material"), cell.material))
            return false;
    cell.extra = unknownKeys(j, {"x", "z", "module", "rotation", "material"});
    return true;
}

bool LevelReader::readLight(const Json& j, const std::string& path, Light& light) {
    if (!expectObject(j, path))
        return false;
    std::string type;
    if (!readRequired(j, path, "type", type))
        return false;
    if (type == "point")
        light.type = LightType::Point;
    else if (type == "spot")
        light.type = LightType::Spot;
    else
        return fail(childPath(path, "type"),
                    "unknown light type \"" + type + "\"; expected point or spot");

    if (!readRequired(j, path, "position", light.position) ||
        !readRequired(j, path, "intensity", light.intensity) ||
        !checkPosition(childPath(path, "position"), light.position))
        return false;
    for (int i = 0; i < 3; ++i) {
        if (light.intensity[i] < 0)
            return fail(indexPath(childPath(path, "intensity"), i),
                        "intensity " + formatNumber(light.intensity[i]) + " is negative");
        if (light.intensity[i] > kMaxIntensity)
            return fail(indexPath(childPath(path, "intensity"), i),
                        "intensity " + formatNumber(light.intensity[i]) + " is above the limit of " +
                            formatNumber(kMaxIntensity) + " W/sr");
    }

    if (light.type == LightType::Point) {
        light.extra = unknownKeys(j, {"type", "position", "intensity"});
        return true;
    }

    Vec3 direction;
    if (!readRequired(j, path, "direction", direction))
        return false;
    // Scale by the largest component first so huge or tiny finite vectors normalize cleanly.
    double largest =
        std::max({std::abs(direction.x), std::abs(direction.y), std::abs(direction.z)});
    if (largest == 0)
        return fail(childPath(path, "direction"), "direction has zero length");
    // Keep an already-unit vector bit for bit, so a save/load round trip changes nothing.
    if (std::abs(length(direction) - 1.0) > 1e-12)
        direction = normalize(direction / largest);
    light.direction = direction;

    if (!readOptional(j, path, "inner_angle", light.innerAngle) ||
        !readOptional(j, path, "outer_angle", light.outerAngle))
        return false;
    const std::string innerPath = childPath(path, "inner_angle");
    const std::string outerPath = childPath(path, "outer_angle");
    if (light.innerAngle < 0)
        return fail(innerPath, "angle " + formatNumber(light.innerAngle) + " is negative");
    if (light.outerAngle <= 0 || light.outerAngle >= 90)
        return fail(outerPath, "angle " + formatNumber(light.outerAngle) +
                                   " must be above 0 and below 90 degrees");
    if (light.innerAngle > light.outerAngle)
        return fail(innerPath, "inner angle " + formatNumber(light.innerAngle) +
                                   " is larger than outer_angle " + formatNumber(light.outerAngle));
    light.extra = unknownKeys(
        j, {"type", "position", "intensity", "direction", "inner_angle", "outer_angle"});
    return true;
}

bool LevelReader::readObject(const Json& j, const std::string& path, Object& object) {
    if (!expectObject(j, path))
        return false;
    std::string type;
    if (!readRequired(j, path, "type", type))
        return false;
    if (type != "sphere")
        return fail(childPath(path, "type"),
                    "unknown object type \"" + type + "\"; expected sphere");
    object.type = ObjectType::Sphere;
    if (!readRequired(j, path, "position", object.position) ||
        !readOptional(j, path, "radius", object.radius) ||
        !checkPosition(childPath(path, "position"), object.position))
        return false;
    if (object.radius <= 0 || object.radius > kMaxPositionMetres)
        return fail(childPath(path, "radius"),
                    "radius " + formatNumber(object.radius) + " must be above 0 and at most " +
                        formatNumber(kMaxPositionMetres) + " metres");
    object.extra = unknownKeys(j, {"type", "position", "radius"});
    return true;
}

bool LevelReader::readLevel(const Json& root, Level& level) {
    if (!root.is_object())
        return fail("", "expected a JSON object at the top level, got " + describe(root));
    // Format and version first: a newer file need not follow any of the rules below.
    if (!readHeader(root))
        return false;

    if (!readOptional(root, "", "name", level.name) ||
        !readOptional(root, "", "cell_size", level.cellSize))
        return false;
    if (level.cellSize < kMinCellSize || level.cellSize > kMaxCellSize)
        return fail("cell_size", "cell size " + formatNumber(level.cellSize) +
                                     " must be above 0 (at least " + formatNumber(kMinCellSize) +
                                     ") and at most " + formatNumber(kMaxCellSize) + " metres");

    if (auto it = root.find("materials"); it != root.end()) {
        if (!readMaterials(*it, "materials", level.materials, level.materials.extra))
            return false;
    }

    auto cells = root.find("cells");
    if (cells == root.end())
        return fail("cells", "required key is missing");
    if (!cells->is_array())
        return expected("cells", "an array", *cells);
    std::map<std::pair<int, int>, std::size_t> cellIndexAt;
    int minX = 0, maxX = 0, minZ = 0, maxZ = 0;
    for (std::size_t i = 0; i < cells->size(); ++i) {
        std::string path = indexPath("cells", i);
        Cell cell;
        if (!readCell((*cells)[i], path, cell))
            return false;
        auto [it, inserted] = cellIndexAt.emplace(std::pair{cell.x, cell.z}, i);
        if (!inserted)
            return fail(path, "duplicate cell (" + std::to_string(cell.x) + ", " +
                                  std::to_string(cell.z) + "), already given by " +
                                  indexPath("cells", it->second));
        // The grid spans the bounding box: refuse the cell that makes it too wide or deep.
        minX = i == 0 ? cell.x : std::min(minX, cell.x);
        maxX = i == 0 ? cell.x : std::max(maxX, cell.x);
        minZ = i == 0 ? cell.z : std::min(minZ, cell.z);
        maxZ = i == 0 ? cell.z : std::max(maxZ, cell.z);
        if (maxX - minX >= kMaxGridSide || maxZ - minZ >= kMaxGridSide)
            return fail(path, "cell (" + std::to_string(cell.x) + ", " + std::to_string(cell.z) +
                                  ") makes the level " + std::to_string(maxX - minX + 1) + " x " +
                                  std::to_string(maxZ - minZ + 1) + " cells; at most " +
                                  std::to_string(kMaxGridSide) + " along x and along z");
        level.cells.push_back(std::move(cell));
    }

    if (auto lights = root.find("lights"); lights != root.end()) {
        if (!lights->is_array())
            return expected("lights", "an array", *lights);
        if (lights->size() > static_cast<std::size_t>(kMaxLights))
            return fail("lights", std::to_string(lights->size()) + " lights; at most " +
                                      std::to_string(kMaxLights) + " are allowed");
        for (std::size_t i = 0; i < lights->size(); ++i) {
            Light light;
            if (!readLight((*lights)[i], indexPath("lights", i), light))
                return false;
            level.lights.push_back(std::move(light));
        }
    }

    if (auto objects = root.find("objects"); objects != root.end()) {
        if (!objects->is_array())
            return expected("objects", "an array", *objects);
        if (objects->size() > static_cast<std::size_t>(kMaxObjects))
            return fail("objects", std::to_string(objects->size()) + " objects; at most " +
                                       std::to_string(kMaxObjects) + " are allowed");
        for (std::size_t i = 0; i < objects->size(); ++i) {
            Object object;
            if (!readObject((*objects)[i], indexPath("objects", i), object))
                return false;
            level.objects.push_back(std::move(object));
        }
    }

    if (auto settings = root.find("settings"); settings != root.end()) {
        if (!readSettings(*settings, level))
            return false;
    } else if (Status s = checkLevelResolution(level, kDefaultResolution, m_source,
                                               "cells (at the default resolution)");
               !s) {
        m_error.message = s.error();
        return false;
    }

    const Json unknown = unknownKeys(root, {"format", "version", "name", "cell_size", "materials",
                                            "cells", "lights", "objects", "settings"});
    for (auto it = unknown.begin(); it != unknown.end(); ++it)
        level.extra[it.key()] = it.value();
    return true;
}

// ---- Serialization ----------------------------------------------------------------------------

constexpr std::size_t kLineWidth = 100;

std::string scalarText(const Json& j) {
    return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

/// `j` on one line, with a space after each ',' and ':'.
std::string oneLineText(const Json& j) {
    if (!j.is_structured() || j.empty())
        return scalarText(j);
    std::string out(1, j.is_object() ? '{' : '[');
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (it != j.begin())
            out += ", ";
        if (j.is_object())
            out += scalarText(it.key()) + ": ";
        out += oneLineText(it.value());
    }
    out += j.is_object() ? '}' : ']';
    return out;
}

/// Append `j`, which starts at `column` of a line indented by `indent`: on one line when it fits
/// in kLineWidth, else one member per line. Keeps files short and easy to edit by hand
/// ("floor": [0.6, 0.6, 0.6] rather than five lines).
void appendText(const Json& j, std::size_t indent, std::size_t column, std::string& out) {
    std::string flat = oneLineText(j);
    if (!j.is_structured() || j.empty() || column + flat.size() <= kLineWidth) {
        out += flat;
        return;
    }
    const std::string pad(indent + 2, ' ');
    out += j.is_object() ? "{\n" : "[\n";
    for (auto it = j.begin(); it != j.end(); ++it) {
        std::string prefix = pad + (j.is_object() ? scalarText(it.key()) + ": " : "");
        out += prefix;
        appendText(it.value(), pad.size(), prefix.size(), out);
        out += std::next(it) == j.end() ? "\n" : ",\n";
    }
    out += std::string(indent, ' ') + (j.is_object() ? "}" : "]");
}

Json vec3ToJson(const Vec3& v) {
    return Json::array({v.x, v.y, v.z});
}

/// Append unknown keys after the known ones. Known keys win on a clash, which only happens
/// when a model field now writes a key that was unknown when the file was read.
void appendExtra(Json& out, const Json& extra) {
    if (!extra.is_object())
        return;
    for (auto it = extra.begin(); it != extra.end(); ++it)
        if (!out.contains(it.key()))
            out[it.key()] = it.value();
}

Json cellToJson(const Cell& cell) {
    Json j = Json::object();
    j["x"] = cell.x;
    j["z"] = cell.z;
    j["module"] = moduleTypeName(cell.module);
    j["rotation"] = cell.rotation;
    if (!cell.material.empty() || !cell.material.extra.empty()) {
        Json material = Json::object();
        for (SurfaceGroup group : kAllSurfaceGroups)
            if (const std::optional<Vec3>& albedo = overrideSlot(cell.material, group))
                material[surfaceGroupName(group)] = vec3ToJson(*albedo);
        appendExtra(material, cell.material.extra);
        j["material"] = std::move(material);
    }
    appendExtra(j, cell.extra);
    return j;
}

Json lightToJson(const Light& light) {
    Json j = Json::object();
    j["type"] = light.type == LightType::Spot ? "spot" : "point";
    j["position"] = vec3ToJson(light.position);
    j["intensity"] = vec3ToJson(light.intensity);
    if (light.type == LightType::Spot) {
        j["direction"] = vec3ToJson(light.direction);
        j["inner_angle"] = light.innerAngle;
        j["outer_angle"] = light.outerAngle;
    }
    appendExtra(j, light.extra);
    return j;
}

Json objectToJson(const Object& object) {
    Json j = Json::object();
    j["type"] = "sphere";
    j["position"] = vec3ToJson(object.position);
    j["radius"] = object.radius;
    appendExtra(j, object.extra);
    return j;
}

/// Refuse JSON nested deeper than kMaxJsonDepth before parsing it: copying and printing a
/// value recurse once per level, so a deep file would overflow the stack.
Status checkJsonDepth(const std::string& text, const std::string& source) {
    int depth = 0;
    bool inString = false, escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth)
                return Error{source + ": JSON nested deeper than " +
                             std::to_string(kMaxJsonDepth) + " levels at byte " +
                             std::to_string(i)};
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return {};
}

} // namespace

std::int64_t levelVertexCount(const Level& level, int resolution) {
    const std::int64_t perFace = static_cast<std::int64_t>(resolution + 1) * (resolution + 1);
    std::int64_t vertices = 0;
    for (const Cell& cell : level.cells)
        vertices += perFace * (2 + 4 - openSidesAtRotation0(cell.module).count());
    return vertices;
}

Status checkLevelResolution(const Level& level, int resolution, const std::string& source,
                            const std::string& field) {
    const std::string where = source + ": " + field + ": ";
    if (resolution < 1 || resolution > kMaxResolution)
        return Error{where + "resolution " + std::to_string(resolution) +
                     " is out of range [1, " + std::to_string(kMaxResolution) + "]"};
    const std::int64_t vertices = levelVertexCount(level, resolution);
    if (vertices > kMaxLevelVertices)
        return Error{where + std::to_string(level.cells.size()) + " cells at resolution " +
                     std::to_string(resolution) + " make " + std::to_string(vertices) +
                     " lighting vertices; at most " + std::to_string(kMaxLevelVertices) +
                     " are allowed (use a lower resolution or fewer cells)"};
    return {};
}

Result<Level> parseLevel(const std::string& text, const std::string& source) {
    if (Status s = checkJsonDepth(text, source); !s)
        return Error{s.error()};
    // Parse without exceptions; on failure a second pass finds where the error is.
    Json root = Json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (root.is_discarded())
        return jsonSyntaxError(text, source);

    Level level;
    LevelReader reader(source);
    if (!reader.readLevel(root, level))
        return reader.takeError();
    return level;
}

Result<Level> loadLevel(const std::string& path) {
    std::error_code ec;
    if (const auto bytes = std::filesystem::file_size(path, ec);
        !ec && bytes > static_cast<std::uintmax_t>(kMaxLevelFileBytes))
        return Error{path + ": file of " + std::to_string(bytes) + " bytes; level files are at most " +
                     std::to_string(kMaxLevelFileBytes) + " bytes"};
    Result<std::string> text = readFile(path);
    if (!text)
        return Error{text.error()};
    return parseLevel(*text, path);
}

Json levelToJson(const Level& level) {
    Json j = Json::object();
    j["format"] = kFormatName;
    j["version"] = kLevelFormatVersion;
    j["name"] = level.name;
    j["cell_size"] = level.cellSize;

    Json materials = Json::object();
    for (SurfaceGroup group : kAllSurfaceGroups)
        materials[surfaceGroupName(group)] = vec3ToJson(level.materials[group]);
    appendExtra(materials, level.materials.extra);
    j["materials"] = std::move(materials);

    j["cells"] = Json::array();
    for (const Cell& cell : level.cells)
        j["cells"].push_back(cellToJson(cell));
    j["lights"] = Json::array();
    for (const Light& light : level.lights)
        j["lights"].push_back(lightToJson(light));
    j["objects"] = Json::array();
    for (const Object& object : level.objects)
        j["objects"].push_back(objectToJson(object));
    j["settings"] = level.settings;

    appendExtra(j, level.extra);
    return j;
}

namespace {

/// First difference between two JSON values below `path`, or empty.
std::string jsonDifference(const Json& a, const Json& b, const std::string& path) {
    if (a == b)
        return {};
    const std::string where = path.empty() ? "(top level)" : path;
    if (a.is_object() && b.is_object()) {
        for (auto it = a.begin(); it != a.end(); ++it) {
            auto other = b.find(it.key());
            if (other == b.end())
                return childPath(path, it.key()) + ": " + oneLineText(it.value()) + " vs (missing)";
            if (std::string d = jsonDifference(it.value(), *other, childPath(path, it.key()));
                !d.empty())
                return d;
        }
        for (auto it = b.begin(); it != b.end(); ++it)
            if (!a.contains(it.key()))
                return childPath(path, it.key()) + ": (missing) vs " + oneLineText(it.value());
        return where + ": same keys in a different order";
    }
    if (a.is_array() && b.is_array()) {
        for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
            if (std::string d = jsonDifference(a[i], b[i], indexPath(path, i)); !d.empty())
                return d;
        return where + ": " + std::to_string(a.size()) + " elements vs " + std::to_string(b.size());
    }
    return where + ": " + oneLineText(a) + " vs " + oneLineText(b);
}

} // namespace

std::string levelDifference(const Level& a, const Level& b) {
    if (a == b)
        return {};
    std::string d = jsonDifference(levelToJson(a), levelToJson(b), "");
    // Levels can differ where their saved form cannot show it (a key both writes, for one).
    return d.empty() ? "levels differ in a way their saved form does not show" : d;
}

Result<Light> parseLight(const Json& json, const std::string& source, const std::string& path) {
    Light light;
    LevelReader reader(source);
    if (!reader.readOneLight(json, path, light))
        return reader.takeError();
    return light;
}

Result<Object> parseObject(const Json& json, const std::string& source, const std::string& path) {
    Object object;
    LevelReader reader(source);
    if (!reader.readOneObject(json, path, object))
        return reader.takeError();
    return object;
}

Status saveLevel(const Level& level, const std::string& path) {
    std::string text;
    appendText(levelToJson(level), 0, 0, text);
    return writeFileAtomically(path, text + "\n");
}

} // namespace mrt
