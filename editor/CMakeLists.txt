# Headless command-line tool. The GUI (mrt-editor) and the Vulkan renderer join here later.
add_executable(mrt
  cli/main.cpp
  cli/ExitCode.cpp
  cli/ValidateCommand.cpp
  cli/SolveCommand.cpp
  cli/PrecomputeCommand.cpp
  cli/CacheFlags.cpp
  cli/ProgressBar.cpp
)
target_include_directories(mrt PRIVATE cli)
target_link_libraries(mrt PRIVATE mrt_core CLI11::CLI11 mrt_warnings)
