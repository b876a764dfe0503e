#pragma once

#include "mrt/geometry/ModuleType.h"
#include "mrt/util/Vec3.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace mrt {

/// JSON value type that keeps key order, so unknown keys survive a load/save round trip.
using Json = nlohmann::ordered_json;

/// Surface groups of a module; each has its own albedo.
enum class SurfaceGroup : std::uint8_t { Floor = 0, Ceiling = 1, Wall = 2 };
inline constexpr int kSurfaceGroupCount = 3;

/// File name of a surface group ("floor").
const char* surfaceGroupName(SurfaceGroup group);

/// RGB albedo per surface group (each channel in [0, 1)).
struct Materials {
    Vec3 floor{0.6, 0.6, 0.6};
    Vec3 ceiling{0.7, 0.7, 0.7};
    Vec3 wall{0.5, 0.5, 0.5};
    Json extra = Json::object(); ///< unknown keys of the level-wide "materials", kept on save

    const Vec3& operator[](SurfaceGroup g) const {
        return g == SurfaceGroup::Floor ? floor : (g == SurfaceGroup::Ceiling ? ceiling : wall);
    }
    Vec3& operator[](SurfaceGroup g) {
        return g == SurfaceGroup::Floor ? floor : (g == SurfaceGroup::Ceiling ? ceiling : wall);
    }
    bool operator==(const Materials& o) const {
        return floor == o.floor && ceiling == o.ceiling && wall == o.wall;
    }
};

/// Per-cell albedo override: only the groups given replace the level-wide ones.
struct MaterialOverride {
    std::optional<Vec3> floor, ceiling, wall;
    Json extra = Json::object(); ///< unknown keys, kept on save

    bool empty() const { return !floor && !ceiling && !wall; }
    /// The level-wide materials with this override applied.
    Materials appliedTo(const Materials& base) const;
    bool operator==(const MaterialOverride& o) const = default;
};

/// One placed module: grid cell (x, z), type and clockwise rotation in degrees.
struct Cell {
    int x = 0;
    int z = 0;
    ModuleType module = ModuleType::Cross;
    int rotation = 0;
    MaterialOverride material;
    Json extra = Json::object();

    bool operator==(const Cell& o) const = default;
};

enum class LightType : std::uint8_t { Point = 0, Spot = 1 };

/// A point or spot light. Intensity is radiant intensity in W/sr per RGB channel.
struct Light {
    LightType type = LightType::Point;
    Vec3 position;              ///< metres, world space
    Vec3 intensity{10, 10, 10}; ///< W/sr per channel
    Vec3 direction{0, -1, 0};   ///< spot axis (normalized on load)
    double innerAngle = 20;     ///< spot half-angle in degrees: full intensity inside
    double outerAngle = 35;     ///< spot half-angle in degrees: zero outside, smooth between
    Json extra = Json::object();

    /// Equal as saved: the spot fields count only for spot lights (a file does not hold them
    /// for point lights).
    bool operator==(const Light& o) const;
};

enum class ObjectType : std::uint8_t { Sphere = 0 };

/// A dynamic object lit by probes (it receives light, it does not occlude).
struct Object {
    ObjectType type = ObjectType::Sphere;
    Vec3 position;
    double radius = 0.5;
    Json extra = Json::object();

    bool operator==(const Object& o) const = default;
};

/// The level model: what a level file holds. Cell (x, z) spans
/// [x*s, (x+1)*s] x [0, s] x [z*s, (z+1)*s] with s = cellSize.
struct Level {
    std::string name = "untitled";
    double cellSize = 4.0;
    Materials materials;
    std::vector<Cell> cells;
    std::vector<Light> lights;
    std::vector<Object> objects;
    Json settings = Json::object(); ///< free-form settings, kept as written
    Json extra = Json::object();    ///< unknown top-level keys, kept on save

    /// Index of the cell at (x, z), or -1.
    int findCell(int x, int z) const;
    /// Albedo of a surface group in cell `cellIndex`, with its override applied.
    Vec3 albedo(int cellIndex, SurfaceGroup group) const;

    /// Exact equality of everything a level file holds, unknown keys and element order
    /// included (numbers compare bit for bit, up to the sign of zero).
    bool operator==(const Level& o) const;
};

} // namespace mrt
