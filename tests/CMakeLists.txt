find_package(GTest REQUIRED)
include(GoogleTest)

# Module caches the test processes of one ctest run share (TestCache.h), emptied first by
# the test_cache fixture so that no run reads what an older build wrote. MRT_TEST_CACHE_SEED
# names caches to start from instead: the sanitizer pass of tools/bootstrap.sh starts from
# those the plain pass just wrote (README, "Stability").
set(MRT_TEST_CACHE_DIR ${CMAKE_BINARY_DIR}/test_cache)
set(MRT_TEST_CACHE_SEED "" CACHE PATH "Module caches the tests start from (empty: none)")
add_test(NAME test_cache.reset
         COMMAND ${CMAKE_COMMAND} -DDIR=${MRT_TEST_CACHE_DIR} -DSEED=${MRT_TEST_CACHE_SEED}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/reset_test_cache.cmake)
set_tests_properties(test_cache.reset PROPERTIES FIXTURES_SETUP test_cache)

# One executable per unit, each discovered test is one ctest entry.
function(mrt_add_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE mrt_core GTest::gtest_main mrt_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MRT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    MRT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "MRT_TEST_CACHE_DIR=${MRT_TEST_CACHE_DIR}"
               FIXTURES_REQUIRED test_cache)
endfunction()

mrt_add_test(level_io_test)
mrt_add_test(atomic_file_test)
mrt_add_test(module_mesh_test)
mrt_add_test(form_factor_test)
mrt_add_test(direct_light_test)
mrt_add_test(reference_solver_test)
mrt_add_test(in_module_transfer_test)
mrt_add_test(small_product_test)
mrt_add_test(bf16_product_test)
mrt_add_test(parallel_for_test)
target_include_directories(small_product_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_include_directories(bf16_product_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
mrt_add_test(module_basis_test)
mrt_add_test(module_cache_test)
mrt_add_test(mrt_solver_test)
mrt_add_test(interface_field_test)
mrt_add_test(interface_transport_test)
mrt_add_test(mrt_propagation_test)
mrt_add_test(relighter_test)
mrt_add_test(mrt_update_test)
mrt_add_test(layout_edit_test)
mrt_add_test(probe_sh_test)
mrt_add_test(probe_operators_test)
mrt_add_test(probe_lookup_test)
mrt_add_test(probe_accuracy_test)
mrt_add_test(probe_direct_test)
mrt_add_test(probe_script_test)
mrt_add_test(cli_test)
add_dependencies(cli_test mrt)

# Editing model: commands, undo/redo, auto-tiling, warnings, files, scripts.
mrt_add_test(level_editor_test)
mrt_add_test(editor_property_test)
mrt_add_test(auto_tile_test)
mrt_add_test(level_warnings_test)
mrt_add_test(surface_query_test)
mrt_add_test(level_files_test)
mrt_add_test(script_test)
mrt_add_test(script_cli_test)
add_dependencies(script_cli_test mrt)

# Stability: numerical hard cases, random levels, limits, data safety (README "Stability").
mrt_add_test(stability_numerics_test)
mrt_add_test(random_levels_test)
mrt_add_test(stability_limits_test)
add_dependencies(stability_limits_test mrt)
target_compile_definitions(stability_limits_test PRIVATE MRT_WITH_RENDER=$<BOOL:${MRT_BUILD_EDITOR}>)
mrt_add_test(stability_cache_cli_test)
add_dependencies(stability_cache_cli_test mrt)

# Every script under tests/scripts/ is one ctest entry, run headless through `mrt script`.
# Saves go to the build tree; the MRT module cache too, so CI never writes to $HOME.
file(GLOB MRT_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*.json)
foreach(script ${MRT_SCRIPTS})
  get_filename_component(script_name ${script} NAME_WE)
  add_test(NAME script.${script_name}
           COMMAND mrt script --output-dir ${CMAKE_CURRENT_BINARY_DIR}/script_out/${script_name}
                   ${script})
  set_tests_properties(script.${script_name} PROPERTIES
    ENVIRONMENT MRT_CACHE_DIR=${MRT_TEST_CACHE_DIR}/scripts FIXTURES_REQUIRED test_cache)
endforeach()

if(MRT_BUILD_EDITOR)
  # Offscreen renders under the validation layer (zero messages allowed); PNGs go to
  # build/test_output/render/.
  mrt_add_test(render_test)
  target_link_libraries(render_test PRIVATE mrt_render)
  target_compile_definitions(render_test PRIVATE MRT_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test_output")
  # The editor's panel backgrounds as clears (ImGui headless, no device).
  mrt_add_test(panel_backgrounds_test ${PROJECT_SOURCE_DIR}/editor/app/PanelBackgrounds.cpp)
  target_include_directories(panel_backgrounds_test PRIVATE ${PROJECT_SOURCE_DIR}/editor/app)
  target_link_libraries(panel_backgrounds_test PRIVATE PkgConfig::IMGUI Vulkan::Vulkan)
  # mrt-editor under Xvfb driven by xdotool; skipped (77) when xvfb-run or xdotool is missing.
  add_test(NAME gui_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gui_test.sh $<TARGET_FILE:mrt-editor>
                   ${CMAKE_BINARY_DIR}/test_output/gui)
  set_tests_properties(gui_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
    ENVIRONMENT MRT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/gui_cache)
  # --bench-frames in a window and offscreen: the lines the README documents, with numbers.
  add_test(NAME gui_bench_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gui_bench_test.sh $<TARGET_FILE:mrt-editor>
                   ${PROJECT_SOURCE_DIR}/levels/default.json)
  set_tests_properties(gui_bench_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180
    ENVIRONMENT MRT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/gui_cache)
  # The same, killed with SIGKILL after an autosave and started again: the autosave is offered
  # and recovered.
  add_test(NAME gui_autosave_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gui_autosave_test.sh $<TARGET_FILE:mrt-editor>
                   ${CMAKE_BINARY_DIR}/test_output/gui)
  set_tests_properties(gui_autosave_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
    ENVIRONMENT MRT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/gui_cache)
endif()

# Benchmarks (not tests): built with the suite, run by hand or by `mrt bench`.
add_subdirectory(bench)
# The bench's CI smoke: it must run end to end and write its files (no timing is asserted).
# Under the sanitizers timings mean nothing: one repeat runs the same code paths.
set(MRT_BENCH_SMOKE_REPEATS)
if(MRT_SANITIZE)
  set(MRT_BENCH_SMOKE_REPEATS --repeats 1)
endif()
# It shares the tests' cache of default-settings modules: it times relights and its own
# precompute runs (from empty caches of their own), never cache loads.
add_test(NAME bench.quick
  COMMAND mrt bench --quick ${MRT_BENCH_SMOKE_REPEATS}
          --out ${CMAKE_BINARY_DIR}/test_output/bench-quick
          --cache-dir ${MRT_TEST_CACHE_DIR}/defaults-r8)
set_tests_properties(bench.quick PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
                     FIXTURES_REQUIRED test_cache FIXTURES_SETUP bench_output)
# What the bench hands to gnuplot draws the columns it names, and its CSV rows are as wide
# as their headers (bench_plots_test.sh).
add_test(NAME bench.plots
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_plots_test.sh
          ${CMAKE_BINARY_DIR}/test_output/bench-quick)
set_tests_properties(bench.plots PROPERTIES TIMEOUT 60 FIXTURES_REQUIRED bench_output)

# libFuzzer targets and their smoke runs (MRT_FUZZ=ON, clang).
if(MRT_FUZZ)
  add_subdirectory(fuzz)
endif()
