#pragma once
// mrt bench: what each skip of the simulation plan saves, per sample level.

#include "mrt/level/Level.h"

#include <sstream>
#include <string>
#include <vector>

namespace mrt::cli {

/// One skip on one level: the time with the skip (what the Relighter does) and without it
/// (the same work done in full), medians in ms.
struct SkipSaving {
    std::string level, skip, exact;
    double withMs = 0, withoutMs = 0;
};

/// Measures every skip of the plan on `level` at the default settings (resolution 8), with
/// `repeats` runs each: nothing changed, unchanged lights, cells no light reaches, one colour
/// channel (grey levels), the layout followed and the local GI update after an edit.
std::vector<SkipSaving> measureSkips(const std::string& name, const Level& level,
                                     const std::string& cacheDir, int repeats);

} // namespace mrt::cli
