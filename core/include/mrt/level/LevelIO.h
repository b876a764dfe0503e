#pragma once

#include "mrt/level/Level.h"
#include "mrt/util/Result.h"

#include <string>

namespace mrt {

/// Current version of the "mrt-level" file format; newer files are refused.
inline constexpr int kLevelFormatVersion = 1;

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
