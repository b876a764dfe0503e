#include "mrt/geometry/ModuleType.h"

#include "mrt/util/Check.h"

#include <nlohmann/json.hpp>

#include <string>

namespace mrt {

extern const char* const kModuleDefinitionsJson; // generated from modules/modules.json

namespace {

constexpr const char* kTypeNames[kModuleTypeCount] = {"dead_end", "corridor", "corner", "tee",
                                                      "cross"};

/// Open sides per type, read once from the embedded module definitions.
struct ModuleTable {
    SideSet open[kModuleTypeCount];

    ModuleTable() {
        auto doc = nlohmann::json::parse(kModuleDefinitionsJson);
        bool seen[kModuleTypeCount] = {};
        for (const auto& m : doc.at("modules")) {
            auto type = moduleTypeFromName(m.at("name").get<std::string>());
            MRT_CHECK(type.has_value(), "modules.json names an unknown module type");
            int t = static_cast<int>(*type);
            for (const auto& s : m.at("open")) {
                std::string name = s.get<std::string>();
                bool found = false;
                for (Side side : kAllSides)
                    if (name == sideName(side)) {
                        open[t].add(side);
                        found = true;
                    }
                MRT_CHECK(found, "modules.json: unknown side '%s'", name.c_str());
            }
            seen[t] = true;
        }
        for (int t = 0; t < kModuleTypeCount; ++t)
            MRT_CHECK(seen[t], "modules.json lacks module type %s", kTypeNames[t]);
    }
};

const ModuleTable& table() {
    static const ModuleTable t;
    return t;
}

} // namespace

const char* sideName(Side side) {
    switch (side) {
    case Side::North: return "north";
    case Side::East: return "east";
    case Side::South: return "south";
    case Side::West: return "west";
    }
    return "?";
}

const char* moduleTypeName(ModuleType type) { return kTypeNames[static_cast<int>(type)]; }

std::optional<ModuleType> moduleTypeFromName(std::string_view name) {
    for (int t = 0; t < kModuleTypeCount; ++t)
        if (name == kTypeNames[t])
            return static_cast<ModuleType>(t);
    return std::nullopt;
}

SideSet openSidesAtRotation0(ModuleType type) { return table().open[static_cast<int>(type)]; }

} // namespace mrt
