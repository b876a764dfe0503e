# GLSL sources compiled to SPIR-V in the build tree, then embedded in one generated C++ file
# (mrt::render::embeddedShader) so the binaries run from anywhere without a data path.
if(NOT MRT_BUILD_EDITOR)
  return()
endif()

set(MRT_SHADER_SOURCES
  level.vert
  level.frag
  shadow.vert
  color.vert
  color.frag
  object.vert
  object.frag
)
set(MRT_SHADER_INCLUDES
  ${CMAKE_CURRENT_SOURCE_DIR}/common.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/lighting.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/objects.glsl
)

set(MRT_SPIRV_FILES)
foreach(src ${MRT_SHADER_SOURCES})
  set(in ${CMAKE_CURRENT_SOURCE_DIR}/${src})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${src}.spv)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 -o ${out} ${in}
    DEPENDS ${in} ${MRT_SHADER_INCLUDES}
    COMMENT "Compiling shader ${src}"
    VERBATIM)
  list(APPEND MRT_SPIRV_FILES ${out})
endforeach()

set(MRT_SHADERS_CPP ${CMAKE_CURRENT_BINARY_DIR}/EmbeddedShaders.cpp)
add_custom_command(
  OUTPUT ${MRT_SHADERS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${MRT_SHADERS_CPP} "-DINPUTS=${MRT_SPIRV_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_spirv.cmake
  DEPENDS ${MRT_SPIRV_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_spirv.cmake
  COMMENT "Embedding SPIR-V"
  VERBATIM)
add_library(mrt_shaders OBJECT ${MRT_SHADERS_CPP})
target_include_directories(mrt_shaders PRIVATE ${PROJECT_SOURCE_DIR}/editor/render)
