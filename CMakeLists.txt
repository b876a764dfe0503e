cmake_minimum_required(VERSION 3.22)
project(mrt-editor VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(MRT_BUILD_TESTS "Build the test suite and benchmarks" ON)
option(MRT_USE_CCACHE "Compile through ccache when it is installed" ON)
option(MRT_BUILD_EDITOR "Build the Vulkan renderer, mrt render and the mrt-editor GUI" ON)
include(cmake/Sanitizers.cmake) # MRT_SANITIZE, MRT_FUZZ

if(MRT_USE_CCACHE)
  find_program(MRT_CCACHE ccache)
  if(MRT_CCACHE)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${MRT_CCACHE})
  endif()
endif()

# The runtime's matrix products are vectorized by Eigen; let it use this machine's SIMD (AVX2,
# FMA, AVX-512 where present). Builds are made where they run (README, CI), so native is safe;
# turn it off to build for another machine.
option(MRT_NATIVE "Optimize for the building machine's CPU (-march=native)" ON)
if(MRT_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native MRT_HAS_MARCH_NATIVE)
  if(MRT_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings live in one INTERFACE target that every project target links privately.
add_library(mrt_warnings INTERFACE)
target_compile_options(mrt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
if(MRT_BUILD_EDITOR)
  find_package(Vulkan REQUIRED)
  find_package(glfw3 3.3 REQUIRED)
  find_package(glm REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
  find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
endif()

add_subdirectory(modules)
add_subdirectory(core)
add_subdirectory(shaders)
add_subdirectory(editor)

if(MRT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
