#include "Commands.h"
#include "ExitCode.h"

#include "mrt/level/LevelIO.h"

#include <cstdio>

namespace mrt::cli {

int runValidate(const ValidateOptions& options) {
    auto level = loadLevel(options.level);
    if (!level)
        return fail(kExitBadInput, level.error());
    std::printf("%s: valid (%zu cells, %zu lights, %zu objects)\n", options.level.c_str(),
                level->cells.size(), level->lights.size(), level->objects.size());
    return kExitOk;
}

} // namespace mrt::cli
