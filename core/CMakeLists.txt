add_library(mrt_core STATIC
  src/util/AtomicFile.cpp
  src/util/ParallelFor.cpp
  src/util/Text.cpp
  src/geometry/ModuleType.cpp
  src/geometry/ModuleMesh.cpp
  src/geometry/LevelGrid.cpp
  src/geometry/LevelMesh.cpp
  src/level/Level.cpp
  src/level/LevelIO.cpp
  src/level/ChangeSummary.cpp
  src/level/LevelEdit.cpp
  src/level/Command.cpp
  src/level/AutoTile.cpp
  src/level/LevelEditor.cpp
  src/level/LevelWarnings.cpp
  src/level/LevelFiles.cpp
  src/level/Script.cpp
  src/level/ScriptRunner.cpp
  src/runtime/SurfaceQuery.cpp
  src/transport/EmbreeRayScene.cpp
  src/transport/DirectLight.cpp
  src/transport/FormFactor.cpp
  src/transport/CellVisibility.cpp
  src/transport/TransferMatrix.cpp
  src/transport/ReferenceSolver.cpp
  src/transport/LitMesh.cpp
  src/transport/RadianceGather.cpp
  src/precompute/InModuleTransfer.cpp
  src/precompute/LightingPrior.cpp
  src/precompute/ModuleBasis.cpp
  src/precompute/ModulePrecompute.cpp
  src/precompute/ModuleCache.cpp
  src/precompute/InterfaceField.cpp
  src/precompute/ProbeOperators.cpp
  src/runtime/Relighter.cpp
  src/runtime/MrtSolver.cpp
  src/runtime/MrtUpdate.cpp
  src/runtime/LightingError.cpp
  src/runtime/ProbeError.cpp
  src/runtime/SphericalHarmonics.cpp
  src/runtime/LightProbes.cpp
)
target_include_directories(mrt_core PUBLIC include PRIVATE src)
target_link_libraries(mrt_core
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads
  PRIVATE embree mrt_module_data mrt_warnings)
target_compile_definitions(mrt_core PUBLIC MRT_VERSION="${PROJECT_VERSION}")
