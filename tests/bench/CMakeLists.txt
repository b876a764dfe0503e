# Google Benchmark microbenchmarks of the runtime kernels. Not part of ctest (timings belong to
# benchmarks, never to tests); run them from build/bin, e.g.
#   build/bin/mrt_kernels_bench --benchmark_min_time=0.2
find_package(benchmark REQUIRED)

function(mrt_add_bench name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE mrt_core benchmark::benchmark mrt_warnings)
  target_compile_definitions(${name} PRIVATE MRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

mrt_add_bench(mrt_kernels_bench)
mrt_add_bench(probe_bench)
# The products alone read the runtime's private kernel headers.
mrt_add_bench(product_bench)
target_include_directories(product_bench PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
