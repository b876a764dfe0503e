#pragma once

#include "mrt/geometry/Side.h"

#include <array>
#include <optional>
#include <string_view>

namespace mrt {

/// The five cube module types, named by their walls.
enum class ModuleType : std::uint8_t { DeadEnd = 0, Corridor, Corner, Tee, Cross };

inline constexpr int kModuleTypeCount = 5;
inline constexpr std::array<ModuleType, kModuleTypeCount> kAllModuleTypes = {
    ModuleType::DeadEnd, ModuleType::Corridor, ModuleType::Corner, ModuleType::Tee,
    ModuleType::Cross};

/// File name of a type ("dead_end").
const char* moduleTypeName(ModuleType type);

/// Parse a file name of a type; empty when unknown.
std::optional<ModuleType> moduleTypeFromName(std::string_view name);

/// Open sides of a type at rotation 0, from the module definitions in modules/modules.json.
SideSet openSidesAtRotation0(ModuleType type);

/// Open sides of a placed module, rotated clockwise by `rotationDeg`.
inline SideSet openSides(ModuleType type, int rotationDeg) {
    return openSidesAtRotation0(type).rotated(rotationDeg);
}

/// True for the rotations a module may have: 0, 90, 180, 270.
constexpr bool isValidRotation(int rotationDeg) {
    return rotationDeg == 0 || rotationDeg == 90 || rotationDeg == 180 || rotationDeg == 270;
}

} // namespace mrt
