# Writes OUTPUT: a C++ source defining mrt::render::embeddedShader(name) over the SPIR-V files
# in INPUTS (a list), each keyed by its file name without ".spv" ("level.frag").
set(body "")
set(table "")
set(index 0)
foreach(path ${INPUTS})
  get_filename_component(name ${path} NAME)
  string(REGEX REPLACE "\\.spv$" "" name ${name})
  file(READ ${path} hex HEX)
  string(LENGTH "${hex}" hexLength)
  math(EXPR bytes "${hexLength} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," hex "${hex}")
  string(APPEND body "alignas(4) const unsigned char kShader${index}[] = {${hex}};\n")
  string(APPEND table "    {\"${name}\", kShader${index}, ${bytes}},\n")
  math(EXPR index "${index} + 1")
endforeach()
file(WRITE ${OUTPUT} "// Generated from shaders/*.spv; do not edit.
#include \"EmbeddedShaders.h\"
#include <cstring>
namespace mrt::render {
namespace {
${body}
struct Entry { const char* name; const unsigned char* data; std::size_t bytes; };
const Entry kEntries[] = {
${table}};
} // namespace
ShaderCode embeddedShader(const char* name) {
    for (const Entry& e : kEntries)
        if (std::strcmp(e.name, name) == 0)
            return {reinterpret_cast<const std::uint32_t*>(e.data), e.bytes};
    return {};
}
} // namespace mrt::render
")
