#pragma once

#include "mrt/util/Result.h"

#include <string>
#include <string_view>

namespace mrt {

/// Replace `path` with `contents` atomically: write "<path>.tmp-<pid>" in the same folder,
/// fsync it, rename it over `path`, fsync the folder. A crash at any point leaves either
/// the old file or the new one, never a mix.
Status writeFileAtomically(const std::string& path, std::string_view contents);

/// Read a whole file; the error names the file.
Result<std::string> readFile(const std::string& path);

} // namespace mrt
