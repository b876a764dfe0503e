#include "mrt/level/Command.h"
#include "mrt/util/Text.h"

#include "mrt/level/AutoTile.h"
#include "mrt/level/LevelEdit.h"

#include <algorithm>
#include <cmath>

namespace mrt {
namespace {

/// The same bound on cell coordinates as level files have.
constexpr int kMaxEditCoordinate = 100000;

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

Status checkCoordinate(int x, int z) {
    if (std::abs(x) > kMaxEditCoordinate || std::abs(z) > kMaxEditCoordinate)
        return Error{"cell " + cellText(x, z) + " is out of range (at most " +
                     std::to_string(kMaxEditCoordinate) + " from 0)"};
    return {};
}

Result<int> existingCell(const Level& level, int x, int z) {
    const int index = level.findCell(x, z);
    if (index < 0)
        return Error{"no cell at " + cellText(x, z)};
    return index;
}

Status checkIndex(int index, std::size_t size, const char* what) {
    if (index < 0 || static_cast<std::size_t>(index) >= size)
        return Error{"no " + std::string(what) + " " + std::to_string(index) + " (the level has " +
                     std::to_string(size) + ")"};
    return {};
}

Status checkPosition(const Vec3& p) {
    if (!finite(p))
        return Error{"position " + exactText(p) + " is not finite"};
    return {};
}

Status checkAlbedo(const Vec3& a) {
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(a[i]) || a[i] < 0 || a[i] >= 1)
            return Error{"albedo " + exactText(a) +
                         " must have each channel in [0, 1) (1 would break energy conservation)"};
    return {};
}

/// A light as a level file would accept it; a spot direction normalized as loading does.
Result<Light> checkedLight(Light light) {
    if (Status s = checkPosition(light.position); !s)
        return Error{s.error()};
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(light.intensity[i]) || light.intensity[i] < 0)
            return Error{"intensity " + exactText(light.intensity) +
                         " must be finite and not negative"};
    if (light.type != LightType::Spot)
        return light;
    const Vec3 d = light.direction;
    const double largest = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    if (!finite(d) || largest == 0)
        return Error{"spot direction " + exactText(d) + " must be finite and not zero"};
    if (std::abs(length(d) - 1.0) > 1e-12)
        light.direction = normalize(d / largest);
    if (!std::isfinite(light.innerAngle) || light.innerAngle < 0)
        return Error{"inner_angle " + exactText(light.innerAngle) + " must not be negative"};
    if (!std::isfinite(light.outerAngle) || light.outerAngle <= 0 || light.outerAngle >= 90)
        return Error{"outer_angle " + exactText(light.outerAngle) +
                     " must be above 0 and below 90 degrees"};
    if (light.innerAngle > light.outerAngle)
        return Error{"inner_angle " + exactText(light.innerAngle) + " is larger than outer_angle " +
                     exactText(light.outerAngle)};
    return light;
}

Status checkObject(const Object& object) {
    if (Status s = checkPosition(object.position); !s)
        return s;
    if (!std::isfinite(object.radius) || object.radius <= 0)
        return Error{"radius " + exactText(object.radius) + " must be above 0"};
    return {};
}

/// Give each listed cell that exists the tile its neighbours call for.
void retile(Level& level, const std::vector<CellCoord>& coords, LevelEdit& edit) {
    for (const CellCoord& c : coords) {
        const int index = level.findCell(c.x, c.z);
        if (index < 0)
            continue;
        const TileChoice tile = autoTile(occupiedNeighbours(level, c.x, c.z));
        Cell cell = level.cells[static_cast<std::size_t>(index)];
        cell.module = tile.module;
        cell.rotation = tile.rotation;
        edit.replaceCell(level, index, std::move(cell));
    }
}

/// `cells` and their four neighbours, each once, in a fixed order.
std::vector<CellCoord> withNeighbours(const std::vector<CellCoord>& cells) {
    std::vector<CellCoord> out;
    auto add = [&](CellCoord c) {
        if (std::find(out.begin(), out.end(), c) == out.end())
            out.push_back(c);
    };
    for (const CellCoord& c : cells) {
        add(c);
        for (Side side : kAllSides) {
            const auto step = sideStep(side);
            add({c.x + step[0], c.z + step[1]});
        }
    }
    return out;
}

/// Runs one command. Every check comes before the first change, so an error changes nothing.
struct Executor {
    Level& level;
    LevelEdit& edit;

    Status operator()(const PlaceModule& c) {
        if (Status s = checkCoordinate(c.x, c.z); !s)
            return s;
        if (!isValidRotation(c.rotation))
            return Error{"rotation " + std::to_string(c.rotation) +
                         " is not one of 0, 90, 180, 270"};
        const int index = level.findCell(c.x, c.z);
        if (index < 0) {
            Cell cell;
            cell.x = c.x;
            cell.z = c.z;
            cell.module = c.module;
            cell.rotation = c.rotation;
            edit.insertCell(level, static_cast<int>(level.cells.size()), std::move(cell));
            return {};
        }
        Cell cell = level.cells[static_cast<std::size_t>(index)];
        cell.module = c.module;
        cell.rotation = c.rotation;
        edit.replaceCell(level, index, std::move(cell));
        return {};
    }

    Status operator()(const EraseCell& c) {
        Result<int> index = existingCell(level, c.x, c.z);
        if (!index)
            return Error{index.error()};
        edit.eraseCell(level, *index);
        if (c.autoTile) {
            std::vector<CellCoord> around = withNeighbours({{c.x, c.z}});
            around.erase(around.begin()); // the erased cell itself
            retile(level, around, edit);
        }
        return {};
    }

    Status operator()(const RotateCell& c) {
        Result<int> index = existingCell(level, c.x, c.z);
        if (!index)
            return Error{index.error()};
        Cell cell = level.cells[static_cast<std::size_t>(*index)];
        cell.rotation = (cell.rotation + (c.clockwise ? 90 : 270)) % 360;
        edit.replaceCell(level, *index, std::move(cell));
        return {};
    }

    Status operator()(const SetModuleType& c) {
        Result<int> index = existingCell(level, c.x, c.z);
        if (!index)
            return Error{index.error()};
        Cell cell = level.cells[static_cast<std::size_t>(*index)];
        cell.module = c.module;
        edit.replaceCell(level, *index, std::move(cell));
        return {};
    }

    Status operator()(const PaintCells& c) {
        for (const CellCoord& coord : c.cells)
            if (Status s = checkCoordinate(coord.x, coord.z); !s)
                return s;
        for (const CellCoord& coord : c.cells) {
            const int index = level.findCell(coord.x, coord.z);
            if (c.erase && index >= 0) {
                edit.eraseCell(level, index);
            } else if (!c.erase && index < 0) {
                Cell cell;
                cell.x = coord.x;
                cell.z = coord.z;
                edit.insertCell(level, static_cast<int>(level.cells.size()), std::move(cell));
            }
        }
        retile(level, withNeighbours(c.cells), edit);
        return {};
    }

    Status operator()(const AddLight& c) {
        Result<Light> light = checkedLight(c.light);
        if (!light)
            return Error{light.error()};
        edit.insertLight(level, static_cast<int>(level.lights.size()), std::move(*light));
        return {};
    }

    Status operator()(const MoveLight& c) {
        if (Status s = checkIndex(c.index, level.lights.size(), "light"); !s)
            return s;
        if (Status s = checkPosition(c.position); !s)
            return s;
        Light light = level.lights[static_cast<std::size_t>(c.index)];
        light.position = c.position;
        edit.replaceLight(level, c.index, std::move(light));
        return {};
    }

    Status operator()(const EditLight& c) {
        if (Status s = checkIndex(c.index, level.lights.size(), "light"); !s)
            return s;
        Result<Light> light = checkedLight(c.light);
        if (!light)
            return Error{light.error()};
        edit.replaceLight(level, c.index, std::move(*light));
        return {};
    }

    Status operator()(const RemoveLight& c) {
        if (Status s = checkIndex(c.index, level.lights.size(), "light"); !s)
            return s;
        edit.eraseLight(level, c.index);
        return {};
    }

    Status operator()(const AddObject& c) {
        if (Status s = checkObject(c.object); !s)
            return s;
        edit.insertObject(level, static_cast<int>(level.objects.size()), c.object);
        return {};
    }

    Status operator()(const MoveObject& c) {
        if (Status s = checkIndex(c.index, level.objects.size(), "object"); !s)
            return s;
        if (Status s = checkPosition(c.position); !s)
            return s;
        Object object = level.objects[static_cast<std::size_t>(c.index)];
        object.position = c.position;
        edit.replaceObject(level, c.index, std::move(object));
        return {};
    }

    Status operator()(const EditObject& c) {
        if (Status s = checkIndex(c.index, level.objects.size(), "object"); !s)
            return s;
        if (Status s = checkObject(c.object); !s)
            return s;
        edit.replaceObject(level, c.index, c.object);
        return {};
    }

    Status operator()(const RemoveObject& c) {
        if (Status s = checkIndex(c.index, level.objects.size(), "object"); !s)
            return s;
        edit.eraseObject(level, c.index);
        return {};
    }

    Status operator()(const SetLevelMaterial& c) {
        if (Status s = checkAlbedo(c.albedo); !s)
            return s;
        Materials materials = level.materials;
        materials[c.group] = c.albedo;
        edit.replaceMaterials(level, std::move(materials));
        return {};
    }

    Status operator()(const SetCellMaterial& c) {
        Result<int> index = existingCell(level, c.x, c.z);
        if (!index)
            return Error{index.error()};
        if (c.albedo)
            if (Status s = checkAlbedo(*c.albedo); !s)
                return s;
        Cell cell = level.cells[static_cast<std::size_t>(*index)];
        std::optional<Vec3>& slot =
            c.group == SurfaceGroup::Floor
                ? cell.material.floor
                : (c.group == SurfaceGroup::Ceiling ? cell.material.ceiling : cell.material.wall);
        slot = c.albedo;
        edit.replaceCell(level, *index, std::move(cell));
        return {};
    }

    Status operator()(const SetSetting& c) {
        if (c.key.empty())
            return Error{"a setting needs a key"};
        Json settings = level.settings;
        if (c.value)
            settings[c.key] = *c.value;
        else
            settings.erase(c.key);
        edit.replaceSettings(level, std::move(settings));
        return {};
    }

    Status operator()(const RenameLevel& c) {
        edit.replaceName(level, c.name);
        return {};
    }
};

struct Namer {
    std::string operator()(const PlaceModule& c) const {
        return std::string("Place ") + moduleTypeName(c.module);
    }
    std::string operator()(const EraseCell&) const { return "Erase cell"; }
    std::string operator()(const RotateCell& c) const {
        return c.clockwise ? "Rotate clockwise" : "Rotate counter-clockwise";
    }
    std::string operator()(const SetModuleType& c) const {
        return std::string("Change to ") + moduleTypeName(c.module);
    }
    std::string operator()(const PaintCells& c) const { return c.erase ? "Erase paint" : "Paint"; }
    std::string operator()(const AddLight& c) const {
        return c.light.type == LightType::Spot ? "Add spot light" : "Add point light";
    }
    std::string operator()(const MoveLight&) const { return "Move light"; }
    std::string operator()(const EditLight&) const { return "Edit light"; }
    std::string operator()(const RemoveLight&) const { return "Remove light"; }
    std::string operator()(const AddObject&) const { return "Add sphere"; }
    std::string operator()(const MoveObject&) const { return "Move object"; }
    std::string operator()(const EditObject&) const { return "Edit object"; }
    std::string operator()(const RemoveObject&) const { return "Remove object"; }
    std::string operator()(const SetLevelMaterial& c) const {
        return std::string("Set ") + surfaceGroupName(c.group) + " material";
    }
    std::string operator()(const SetCellMaterial& c) const {
        return std::string(c.albedo ? "Set cell " : "Clear cell ") + surfaceGroupName(c.group) +
               " material";
    }
    std::string operator()(const SetSetting& c) const { return "Change setting " + c.key; }
    std::string operator()(const RenameLevel&) const { return "Rename level"; }
};

} // namespace

std::string commandName(const Command& command) {
    return std::visit(Namer{}, command);
}

Status executeCommand(Level& level, const Command& command, LevelEdit& edit) {
    return std::visit(Executor{level, edit}, command);
}

} // namespace mrt
