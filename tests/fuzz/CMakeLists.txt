# libFuzzer targets for the three loaders (MRT_FUZZ=ON, clang; see cmake/Sanitizers.cmake).
# Each gets a short smoke run under ctest (fuzz.NAME): the committed seeds plus what it finds,
# for MRT_FUZZ_SECONDS each. Long runs by hand, one worker each, e.g.
#   build-asan/bin/level_loader_fuzz -max_total_time=600 -dict=tests/fuzz/level.dict \
#       build-asan/tests/fuzz/work/level tests/fuzz/corpus/level
set(MRT_FUZZ_SECONDS 10 CACHE STRING "Seconds of each fuzz smoke run under ctest")

function(mrt_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE mrt_core mrt_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

mrt_add_fuzzer(level_loader_fuzz)
mrt_add_fuzzer(script_loader_fuzz)
mrt_add_fuzzer(cache_loader_fuzz)

# The cache seeds are real cache files, generated (not committed): a tiny precompute.
add_executable(cache_seed_gen cache_seed_gen.cpp)
target_link_libraries(cache_seed_gen PRIVATE mrt_core mrt_warnings)
target_include_directories(cache_seed_gen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set(MRT_CACHE_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/corpus/cache)
add_custom_command(
  OUTPUT ${MRT_CACHE_SEEDS}/stamp
  COMMAND cache_seed_gen ${MRT_CACHE_SEEDS}
  COMMAND ${CMAKE_COMMAND} -E touch ${MRT_CACHE_SEEDS}/stamp
  DEPENDS cache_seed_gen
  COMMENT "Generating the cache fuzz seeds")
add_custom_target(mrt_cache_seeds ALL DEPENDS ${MRT_CACHE_SEEDS}/stamp)

# Smoke runs: new inputs go to work/NAME in the build tree, crashes to artifacts/.
set(seeds_level ${CMAKE_CURRENT_SOURCE_DIR}/corpus/level)
set(seeds_script ${CMAKE_CURRENT_SOURCE_DIR}/corpus/script)
set(seeds_cache ${MRT_CACHE_SEEDS})
set(dict_level -dict=${CMAKE_CURRENT_SOURCE_DIR}/level.dict)
set(dict_script -dict=${CMAKE_CURRENT_SOURCE_DIR}/script.dict)
set(dict_cache)
foreach(kind level script cache)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${kind})
  file(MAKE_DIRECTORY ${work} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  add_test(NAME fuzz.${kind}_loader
           COMMAND ${kind}_loader_fuzz -max_total_time=${MRT_FUZZ_SECONDS} -seed=1 -timeout=10
                   -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 ${dict_${kind}}
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${kind}-
                   ${work} ${seeds_${kind}})
  set_tests_properties(fuzz.${kind}_loader PROPERTIES TIMEOUT 120
    ENVIRONMENT "UBSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/cmake/ubsan.supp:print_stacktrace=1")
endforeach()
