#pragma once

#include "mrt/level/Level.h"
#include "mrt/util/Result.h"

#include <cstdint>
#include <string>

namespace mrt {

/// Current version of the "mrt-level" file format; newer files are refused.
inline constexpr int kLevelFormatVersion = 1;

// Limits of what a level may hold, checked where a level enters (parseLevel, loadLevel), so a
// file can never make the editor or `mrt` run out of memory or overflow a float. Each refusal
// names the file and the field. A 64 x 64 maze at the default resolution is well inside.
/// Cells along x or along z of the level's bounding box (the dense grid is side^2 entries).
inline constexpr int kMaxGridSide = 256;
/// Lights in a level (direct light costs vertices x lights shadow rays).
inline constexpr int kMaxLights = 1024;
/// Dynamic objects in a level.
inline constexpr int kMaxObjects = 1024;
/// Lighting vertices of the level at its resolution (settings.resolution, else the default):
/// about 200 bytes each in the level mesh, so 4 Mi vertices stay below 1 GB.
inline constexpr std::int64_t kMaxLevelVertices = std::int64_t{1} << 22;
/// Size of a level file, bytes (a 256 x 256 level with every field is about 6 MB).
inline constexpr std::int64_t kMaxLevelFileBytes = std::int64_t{64} << 20;
/// Nesting depth of the JSON text (a level needs 5; deeper unknown keys are refused).
inline constexpr int kMaxJsonDepth = 64;
/// Largest |coordinate| of a light or object position, metres (floats hold it exactly enough).
inline constexpr double kMaxPositionMetres = 1e9;
/// Largest light intensity, W/sr per channel (the clamped irradiance stays far from float max).
inline constexpr double kMaxIntensity = 1e12;
/// Smallest cell size, metres.
inline constexpr double kMinCellSize = 0.01;

/// Lighting vertices of `level` tessellated at `resolution` (quads per face edge).
std::int64_t levelVertexCount(const Level& level, int resolution);

/// Refuse a level whose mesh at `resolution` would exceed kMaxLevelVertices, or a resolution
/// outside [1, kMaxResolution]. `source` and `field` name where the resolution came from in
/// the message ("a.json: settings.resolution: ...", "--resolution: ...").
Status checkLevelResolution(const Level& level, int resolution, const std::string& source,
                            const std::string& field);

/// Parse and validate a level from JSON text. `source` names the file in messages.
/// Errors read "<source>: <json.path>: <problem>", e.g. "a.json: cells[3].rotation: ...".
Result<Level> parseLevel(const std::string& text, const std::string& source);

/// Read, parse and validate a level file.
Result<Level> loadLevel(const std::string& path);

/// Serialize a level to JSON (known fields first, then unknown keys as they were read).
Json levelToJson(const Level& level);

/// Where two levels first differ, as "<json.path>: <value in a> vs <value in b>", over their
/// saved form (levelToJson); empty when they save identically.
std::string levelDifference(const Level& a, const Level& b);

/// Parse and validate one light as a level file holds it; errors read "<source>: <path>...: ".
Result<Light> parseLight(const Json& json, const std::string& source, const std::string& path);

/// Parse and validate one object as a level file holds it; errors as for parseLight.
Result<Object> parseObject(const Json& json, const std::string& source, const std::string& path);

/// Write a level atomically: a temporary file beside the target, flushed, then renamed.
Status saveLevel(const Level& level, const std::string& path);

} // namespace mrt
