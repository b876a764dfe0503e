# Sanitizer and fuzzing builds, for every target of the project.
#   MRT_SANITIZE=ON  AddressSanitizer + UndefinedBehaviorSanitizer (gcc or clang); any report
#                    stops the program with a non-zero exit, so ctest fails on it.
#   MRT_FUZZ=ON      also build the libFuzzer targets under tests/fuzz/ (clang only): every
#                    target is compiled with coverage instrumentation (fuzzer-no-link) so the
#                    fuzzers see the library's branches; the fuzz targets link libFuzzer.
# Use a build folder of its own (build-asan), -O1: tools/bootstrap.sh test does.
option(MRT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MRT_FUZZ "Build the libFuzzer targets (needs clang; implies MRT_SANITIZE)" OFF)

if(MRT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MRT_FUZZ needs clang (libFuzzer); configure with "
                        "-DCMAKE_CXX_COMPILER=clang++-14 or turn MRT_FUZZ off")
  endif()
  set(MRT_SANITIZE ON CACHE BOOL "" FORCE)
endif()

if(MRT_SANITIZE)
  set(MRT_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
                          -fno-omit-frame-pointer)
  add_compile_options(${MRT_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
  if(MRT_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()
