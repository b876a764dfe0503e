#pragma once

#include "mrt/level/Command.h"
#include "mrt/level/LevelWarnings.h"
#include "mrt/util/Result.h"

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mrt {

/// Current version of the "mrt-script" format; newer scripts are refused.
inline constexpr int kScriptFormatVersion = 1;

/// Undo `count` steps, or all of them.
struct UndoStep {
    int count = 1; ///< steps to undo; stops early (and fails) when the history runs out
    bool all = false;
};
/// Redo `count` steps, or all of them.
struct RedoStep {
    int count = 1;
    bool all = false;
};
/// Open a group: the steps until the matching EndGroupStep are one undo step.
struct BeginGroupStep {
    std::string name;
};
/// Close the open group.
struct EndGroupStep {};
/// Undo what the open group did and close it without recording a step.
struct CancelGroupStep {};
/// Light the level now with the level's settings overlaid by `settings` (Relighter keys);
/// later lighting expectations use these settings.
struct RelightStep {
    Json settings = Json::object();
};
/// Save the level (atomically); marks it clean.
struct SaveStep {
    std::string path;    ///< as written; relative paths resolve against the output folder
    bool backup = false; ///< keep the replaced file as "<path>.bak"
};
/// Load a level; starts a new history.
struct LoadStep {
    std::string path; ///< relative: a file saved earlier by this script, else beside the script
};

/// The cell at (x, z) exists, with this type, rotation and open sides where given.
struct ExpectCell {
    int x = 0, z = 0;
    std::optional<ModuleType> module;
    std::optional<int> rotation;
    std::optional<SideSet> open; ///< world-frame open sides
};
/// No cell at (x, z).
struct ExpectEmpty {
    int x = 0, z = 0;
};
/// The level has this many cells, lights, objects and warnings, where given.
struct ExpectCount {
    std::optional<int> cells, lights, objects, warnings;
};
/// A warning matching `contains` (and `kind`) is present, or absent.
struct ExpectWarning {
    std::string contains;            ///< text the message must contain (empty: any)
    std::optional<WarningKind> kind; ///< and of this kind, when given
    bool present = true;             ///< false: no such warning may be there
};
/// Which lighting an irradiance expectation reads.
enum class IrradianceComponent : std::uint8_t { Direct, Indirect, Total };
/// Irradiance at a surface point or over a cell: a value, and/or close to the reference solve.
struct ExpectIrradiance {
    std::optional<Vec3> at;              ///< world point on a surface...
    Vec3 normal{0, 1, 0};                ///< ...facing this way
    std::optional<CellCoord> cell;       ///< or: area-weighted mean over a cell
    bool wholeLevel = false;             ///< or: area-weighted mean over every cell
    std::optional<SurfaceGroup> surface; ///< ...over one surface group only
    IrradianceComponent component = IrradianceComponent::Total;
    int channel = -1;                         ///< 0, 1, 2 for R, G, B; -1 the mean of the three
    std::optional<double> value;              ///< expected W/m^2...
    double tolerance = 0;                     ///< ...within this relative tolerance
    double absoluteTolerance = 0;             ///< ...plus this many W/m^2
    std::optional<double> referenceTolerance; ///< relative distance to the reference solve
    /// "probe_irradiance": read the light probes at `at` (any point in a cell) facing `normal`
    /// instead of a surface; the reference is the reference solve's radiosity gathered there.
    bool probe = false;
};
/// The level equals a level file exactly.
struct ExpectLevelEquals {
    std::string path; ///< resolved as for LoadStep
};
/// Light `index` exists, at this position and intensity where given.
struct ExpectLight {
    int index = 0;
    std::optional<Vec3> position, intensity;
};
/// Object `index` exists, at this position and radius where given.
struct ExpectObject {
    int index = 0;
    std::optional<Vec3> position;
    std::optional<double> radius;
};
/// An albedo: level-wide, or effective in one cell.
struct ExpectMaterial {
    std::optional<CellCoord> cell; ///< effective albedo in this cell; none: level-wide
    SurfaceGroup group = SurfaceGroup::Wall;
    Vec3 albedo;
};
/// A settings key has this value, or is absent.
struct ExpectSetting {
    std::string key;
    std::optional<Json> value; ///< none: the key must be absent
};
/// Undo / redo step counts and names, and the dirty flag, where given.
struct ExpectHistory {
    std::optional<int> undo, redo; ///< steps that can be undone / redone
    std::optional<std::string> undoName, redoName;
    std::optional<bool> dirty;
};

/// One step of a script: what it does, and where it is for messages.
struct ScriptStep {
    int index = 0;     ///< position in "steps"
    std::string label; ///< "paint", "expect cell": names the step in messages
    std::variant<Command, UndoStep, RedoStep, BeginGroupStep, EndGroupStep, CancelGroupStep,
                 RelightStep, SaveStep, LoadStep, ExpectCell, ExpectEmpty, ExpectCount,
                 ExpectWarning, ExpectIrradiance, ExpectLevelEquals, ExpectLight, ExpectObject,
                 ExpectMaterial, ExpectSetting, ExpectHistory>
        action;
};

/// A parsed, validated "mrt-script" file.
struct Script {
    std::string path;                 ///< the file, as given
    std::optional<std::string> level; ///< level to start from, as written (relative: to the script)
    std::vector<ScriptStep> steps;
};

/// Parse and validate a script. `source` names the file in messages and is the base of its
/// relative paths. Errors read "<source>: steps[3].x: expected an integer, got string".
Result<Script> parseScript(const std::string& text, const std::string& source);

/// Read and parse a script file.
Result<Script> loadScript(const std::string& path);

} // namespace mrt
