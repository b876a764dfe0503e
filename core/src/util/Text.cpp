#include "mrt/util/Text.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace mrt {

std::string exactText(double v) {
    if (std::isfinite(v) && v == std::trunc(v) && std::abs(v) < 1e15)
        return std::to_string(static_cast<long long>(v));
    return nlohmann::json(v).dump();
}

std::string exactText(const Vec3& v) {
    // Appends, not a chain of +: GCC 12 warns falsely (-Wrestrict) on "(" + std::string.
    std::string out = "(";
    out += exactText(v.x);
    out += ", ";
    out += exactText(v.y);
    out += ", ";
    out += exactText(v.z);
    out += ")";
    return out;
}

std::string cellText(int x, int z) {
    std::string out = "(";
    out += std::to_string(x);
    out += ", ";
    out += std::to_string(z);
    out += ")";
    return out;
}

} // namespace mrt
