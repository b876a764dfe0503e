#pragma once

#include "mrt/util/Vec3.h"

#include <string>

namespace mrt {

/// "95" for whole numbers, else the shortest text that reads back exactly (for messages that
/// quote what a file or command said).
std::string exactText(double v);
/// "(x, y, z)" with exactText numbers.
std::string exactText(const Vec3& v);
/// "(x, z)": a grid cell in messages.
std::string cellText(int x, int z);
/// `text` with control characters escaped ("\n", "\u0001"), so a message that quotes a key
/// or a value from a file stays on one line.
std::string oneLine(const std::string& text);

} // namespace mrt
