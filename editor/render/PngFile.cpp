#include "PngFile.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cstdio>
#include <filesystem>

namespace mrt::render {

Status writePng(const std::string& path, const Image& image) {
    std::vector<std::uint8_t> rgb(std::size_t(image.width) * image.height * 3);
    for (std::size_t i = 0; i < std::size_t(image.width) * image.height; ++i)
        for (int k = 0; k < 3; ++k)
            rgb[i * 3 + k] = image.rgba[i * 4 + k];
    const std::string temp = path + ".tmp";
    if (!stbi_write_png(temp.c_str(), image.width, image.height, 3, rgb.data(), image.width * 3))
        return Error{path + ": cannot write PNG"};
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec)
        return Error{path + ": " + ec.message()};
    return {};
}

Result<Image> readPng(const std::string& path) {
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
    if (!data)
        return Error{path + ": cannot read PNG"};
    Image image;
    image.width = w;
    image.height = h;
    image.rgba.assign(data, data + std::size_t(w) * h * 4);
    stbi_image_free(data);
    return image;
}

} // namespace mrt::render
