#pragma once

#include "mrt/geometry/Side.h"
#include "mrt/level/Level.h"

#include <optional>
#include <string>
#include <vector>

namespace mrt {

/// What a level warning is about.
enum class WarningKind : std::uint8_t {
    LightEscapes,  ///< an open side with no open neighbour: light leaves the level there
    LightInWall,   ///< a light inside (or touching) a wall, the floor or the ceiling
    LightOutside,  ///< a light outside every cell
    ObjectOutside, ///< a dynamic object whose centre is outside every cell
};

/// A problem the editor and scripts show; the level is still valid.
struct LevelWarning {
    WarningKind kind = WarningKind::LightEscapes;
    std::string message;      ///< one line for a user, naming the cell, side, light or object
    int cellX = 0, cellZ = 0; ///< the cell concerned (LightEscapes, LightInWall)
    std::optional<Side> side; ///< the side concerned (LightEscapes, LightInWall on a wall)
    int index = -1;           ///< the light or object concerned, else -1
};

/// How close to a surface a light counts as inside it, as a fraction of the cell size
/// (4 cm in a 4 m cell): nearer, its light on that surface is a clamped singularity.
inline constexpr double kLightSurfaceMargin = 0.01;

/// Every warning of a level, in a fixed order: open sides cell by cell, then lights, objects.
std::vector<LevelWarning> levelWarnings(const Level& level);

/// Short file name of a warning kind ("light_escapes").
const char* warningKindName(WarningKind kind);

} // namespace mrt
