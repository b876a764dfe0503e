#pragma once

#include "mrt/util/Result.h"

#include <cstdint>
#include <string>
#include <vector>

namespace mrt::render {

/// RGBA8 pixels, rows top to bottom.
struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
};

/// Write RGBA8 pixels as PNG (alpha dropped), atomically.
Status writePng(const std::string& path, const Image& image);
/// Read a PNG as RGBA8.
Result<Image> readPng(const std::string& path);

} // namespace mrt::render
