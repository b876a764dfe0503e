#pragma once

#include "mrt/level/Level.h"
#include "mrt/runtime/Relighter.h"

#include <memory>

namespace mrt::render {

/// A relight result together with the level snapshot it was computed for (and, for the
/// error view, the reference solve of the same snapshot).
struct LitLevel {
    std::shared_ptr<const Level> level;
    std::shared_ptr<const LevelLighting> lighting;
    std::shared_ptr<const LevelLighting> reference; ///< may be empty
};

} // namespace mrt::render
