#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mrt::render {

/// What the 3D view shows. Values match VIEW_* in shaders/common.glsl.
enum class ViewMode : std::int32_t {
    Full = 0,      ///< direct + indirect, tone mapped
    Direct = 1,    ///< direct light only (per pixel, shadow maps)
    Indirect = 2,  ///< indirect light only (MRT vertex values, bilinear)
    Albedo = 3,    ///< surface colour
    Error = 4,     ///< |indirect - reference indirect| as a heat map
    Wireframe = 5, ///< full lighting with the GI vertex grid and module boundaries
    Probes = 6,    ///< full lighting plus every light probe as a small sphere lit by its SH
};

/// Number of view modes (pipelines are kept per mode).
inline constexpr int kViewModeCount = 7;

inline constexpr std::array<ViewMode, kViewModeCount> kAllViewModes = {
    ViewMode::Full,  ViewMode::Direct,    ViewMode::Indirect, ViewMode::Albedo,
    ViewMode::Error, ViewMode::Wireframe, ViewMode::Probes};

/// Name used on the command line and in the UI ("indirect").
inline const char* viewModeName(ViewMode mode) {
    switch (mode) {
    case ViewMode::Full: return "full";
    case ViewMode::Direct: return "direct";
    case ViewMode::Indirect: return "indirect";
    case ViewMode::Albedo: return "albedo";
    case ViewMode::Error: return "error";
    case ViewMode::Wireframe: return "wireframe";
    case ViewMode::Probes: return "probes";
    }
    return "full";
}

/// Every view mode's name, in enum order (command-line choices).
inline std::vector<std::string> viewModeNames() {
    std::vector<std::string> names;
    for (ViewMode m : kAllViewModes)
        names.push_back(viewModeName(m));
    return names;
}

/// Parse a view mode name; empty when unknown.
inline std::optional<ViewMode> viewModeFromName(std::string_view name) {
    for (ViewMode m : kAllViewModes)
        if (name == viewModeName(m))
            return m;
    return std::nullopt;
}

} // namespace mrt::render
