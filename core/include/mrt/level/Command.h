#pragma once

#include "mrt/level/Level.h"
#include "mrt/util/Result.h"

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mrt {

/// A grid cell coordinate: the cell spans [x*s, (x+1)*s] x [z*s, (z+1)*s].
struct CellCoord {
    int x = 0;
    int z = 0;
    bool operator==(const CellCoord& o) const = default;
};

/// Put a module at (x, z). A cell already there gets the new type and rotation and keeps its
/// material override and unknown keys; a new cell is appended.
struct PlaceModule {
    int x = 0, z = 0;
    ModuleType module = ModuleType::Cross;
    int rotation = 0; ///< degrees clockwise seen from above: 0, 90, 180 or 270
};

/// Remove the cell at (x, z). With `autoTile`, its neighbours are then auto-tiled (as an
/// erase with the paint brush does); without, nothing else changes.
struct EraseCell {
    int x = 0, z = 0;
    bool autoTile = false;
};

/// Turn the cell at (x, z) by 90 degrees, clockwise or counter-clockwise seen from above.
struct RotateCell {
    int x = 0, z = 0;
    bool clockwise = true;
};

/// Change the module type of the cell at (x, z); its rotation stays.
struct SetModuleType {
    int x = 0, z = 0;
    ModuleType module = ModuleType::Cross;
};

/// Paint cells as floor (or, with `erase`, remove them) with auto-tiling: afterwards every
/// painted cell and every neighbour of one has the type and rotation that opens exactly the
/// sides with a cell beyond (see AutoTile.h).
struct PaintCells {
    std::vector<CellCoord> cells;
    bool erase = false;
};

/// Append a light (validated as a level file's light; a spot direction is normalized).
struct AddLight {
    Light light;
};

/// Move light `index` to `position` (metres, world space).
struct MoveLight {
    int index = 0;
    Vec3 position;
};

/// Replace every field of light `index` (type, intensity, cone, unknown keys).
struct EditLight {
    int index = 0;
    Light light;
};

/// Remove light `index`; later lights move down one index.
struct RemoveLight {
    int index = 0;
};

/// Append a dynamic object.
struct AddObject {
    Object object;
};

/// Move object `index` to `position` (metres, world space).
struct MoveObject {
    int index = 0;
    Vec3 position;
};

/// Replace every field of object `index`.
struct EditObject {
    int index = 0;
    Object object;
};

/// Remove object `index`; later objects move down one index.
struct RemoveObject {
    int index = 0;
};

/// Set the level-wide albedo of one surface group (RGB, each in [0, 1)).
struct SetLevelMaterial {
    SurfaceGroup group = SurfaceGroup::Wall;
    Vec3 albedo;
};

/// Override the albedo of one surface group in the cell at (x, z); no albedo clears it.
struct SetCellMaterial {
    int x = 0, z = 0;
    SurfaceGroup group = SurfaceGroup::Wall;
    std::optional<Vec3> albedo;
};

/// Set a key of the level's "settings" to a JSON value; no value removes the key.
struct SetSetting {
    std::string key;
    std::optional<Json> value;
};

/// Give the level a new name.
struct RenameLevel {
    std::string name;
};

/// Every edit a user or a script can make to a level. LevelEditor applies them, undoably.
using Command =
    std::variant<PlaceModule, EraseCell, RotateCell, SetModuleType, PaintCells, AddLight, MoveLight,
                 EditLight, RemoveLight, AddObject, MoveObject, EditObject, RemoveObject,
                 SetLevelMaterial, SetCellMaterial, SetSetting, RenameLevel>;

/// What a command does, for an "Undo <name>" menu entry: "Place corner", "Move light".
std::string commandName(const Command& command);

class LevelEdit;

/// Apply `command` to `level`, recording every change in `edit`. A command that cannot apply
/// (no cell there, an index out of range, a value a level file would refuse) returns an
/// error a user can act on and changes nothing. LevelEditor is the usual caller.
Status executeCommand(Level& level, const Command& command, LevelEdit& edit);

} // namespace mrt
