#pragma once

#include <cstddef>
#include <cstdint>

namespace mrt::render {

/// SPIR-V words of one shader compiled by shaders/CMakeLists.txt and embedded in the binary.
struct ShaderCode {
    const std::uint32_t* words = nullptr;
    std::size_t bytes = 0; ///< 0 when the name is unknown
};

/// The embedded SPIR-V of a shader by its source file name ("level.frag").
ShaderCode embeddedShader(const char* name);

} // namespace mrt::render
