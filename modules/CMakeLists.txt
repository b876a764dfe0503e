# The module definitions are data; embed them in the library so binaries need no data path.
set(MRT_MODULES_JSON ${CMAKE_CURRENT_SOURCE_DIR}/modules.json)
set(MRT_MODULES_CPP ${CMAKE_CURRENT_BINARY_DIR}/ModuleData.cpp)
add_custom_command(
  OUTPUT ${MRT_MODULES_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${MRT_MODULES_JSON} -DOUTPUT=${MRT_MODULES_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${MRT_MODULES_JSON} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding modules/modules.json")
add_library(mrt_module_data OBJECT ${MRT_MODULES_CPP})
