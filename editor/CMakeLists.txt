# Headless command-line tool. The GUI (mrt-editor) and the Vulkan renderer join here later.
add_executable(mrt
  cli/main.cpp
  cli/ExitCode.cpp
  cli/ValidateCommand.cpp
  cli/SolveCommand.cpp
  cli/ScriptCommand.cpp
  cli/PrecomputeCommand.cpp
  cli/CacheFlags.cpp
  cli/ProgressBar.cpp
  cli/BenchCommand.cpp
  cli/BenchSkips.cpp
)
target_include_directories(mrt PRIVATE cli)
target_compile_definitions(mrt PRIVATE MRT_LEVELS_DIR="${PROJECT_SOURCE_DIR}/levels")
target_link_libraries(mrt PRIVATE mrt_core CLI11::CLI11 mrt_warnings)

# Vulkan renderer (offscreen and swapchain share one code path), `mrt render` and mrt-editor.
if(MRT_BUILD_EDITOR)
  add_library(mrt_render STATIC
    render/VulkanContext.cpp
    render/GpuBuffer.cpp
    render/GpuImage.cpp
    render/Camera.cpp
    render/LevelGeometry.cpp
    render/GiAtlas.cpp
    render/ShadowMaps.cpp
    render/LightCulling.cpp
    render/Overlay.cpp
    render/SphereMesh.cpp
    render/ObjectInstances.cpp
    render/Renderer.cpp
    render/OffscreenTarget.cpp
    render/PngFile.cpp
    render/SwapchainTarget.cpp
    $<TARGET_OBJECTS:mrt_shaders>
  )
  target_include_directories(mrt_render PUBLIC render)
  target_compile_definitions(mrt_render PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
  target_link_libraries(mrt_render PUBLIC mrt_core Vulkan::Vulkan glm::glm PRIVATE PkgConfig::STB mrt_warnings)
  # `VkFooCreateInfo info{VK_STRUCTURE_TYPE_FOO}` value-initializes the rest on purpose.
  target_compile_options(mrt_render PRIVATE -Wno-missing-field-initializers)

  target_sources(mrt PRIVATE cli/RenderCommand.cpp)
  target_compile_definitions(mrt PRIVATE MRT_HAVE_RENDER)
  target_link_libraries(mrt PRIVATE mrt_render)

  add_executable(mrt-editor
    app/main.cpp
    app/EditorApp.cpp
    app/RelightWorker.cpp
    app/FileBrowser.cpp
    app/MainMenu.cpp
    app/PalettePanel.cpp
    app/MapPanel.cpp
    app/LightsPanel.cpp
    app/ObjectsPanel.cpp
    app/GiPanel.cpp
    app/HelpOverlay.cpp
    app/StatusBar.cpp
    app/PanelBackgrounds.cpp
  )
  target_include_directories(mrt-editor PRIVATE app)
  target_link_libraries(mrt-editor PRIVATE mrt_render PkgConfig::IMGUI glfw CLI11::CLI11 mrt_warnings)
  target_compile_options(mrt-editor PRIVATE -Wno-missing-field-initializers)
endif()
