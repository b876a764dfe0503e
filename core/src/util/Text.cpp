#include "mrt/util/Text.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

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

std::string oneLine(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\n')
            out += "\\n";
        else if (c == '\r')
            out += "\\r";
        else if (c == '\t')
            out += "\\t";
        else if (u < 0x20 || u == 0x7f) {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\u%04x", u);
            out += escaped;
        } else
            out += c;
    }
    return out;
}

} // namespace mrt
