#include "ExitCode.h"

#include <cstdio>

namespace mrt::cli {

int fail(int code, const std::string& message) {
    std::fprintf(stderr, "mrt: %s\n", message.c_str());
    return code;
}

} // namespace mrt::cli
