#pragma once

#include <string>

namespace mrt::cli {

/// Process exit codes of `mrt`: scripts rely on them.
enum ExitCode : int {
    kExitOk = 0,         ///< success
    kExitRuntime = 1,    ///< the input was fine but something failed (I/O, no convergence)
    kExitBadInput = 2,   ///< a file or an argument was refused
};

/// Print "mrt: <message>" on stderr and return `code`.
int fail(int code, const std::string& message);

} // namespace mrt::cli
