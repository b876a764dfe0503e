#pragma once

#include <string>

namespace mrt::cli {

/// Options of `mrt validate`.
struct ValidateOptions {
    std::string level;
};

/// Options of `mrt solve`.
struct SolveOptions {
    std::string level;
    std::string method = "reference";
    bool json = false;
    std::string plyPath;  ///< empty: no PLY
    int resolution = 0;   ///< 0: from the level's settings, else the default
    double tolerance = 1e-4;
};

int runValidate(const ValidateOptions& options);
int runSolve(const SolveOptions& options);

} // namespace mrt::cli
