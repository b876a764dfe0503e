find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per unit, each discovered test is one ctest entry.
function(mrt_add_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE mrt_core GTest::gtest_main mrt_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MRT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    MRT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

mrt_add_test(level_io_test)
mrt_add_test(atomic_file_test)
mrt_add_test(module_mesh_test)
mrt_add_test(form_factor_test)
mrt_add_test(direct_light_test)
mrt_add_test(reference_solver_test)
mrt_add_test(in_module_transfer_test)
mrt_add_test(module_basis_test)
mrt_add_test(module_cache_test)
mrt_add_test(mrt_solver_test)
mrt_add_test(cli_test)
add_dependencies(cli_test mrt)
