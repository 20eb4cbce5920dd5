# engine: structure-of-arrays batch of RobotToExit grids, stepped by TBB workers; trajectory buffer; rendering.
file(GLOB GRIDPPO_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(gridppo_engine ${GRIDPPO_ENGINE_SOURCES})
add_library(gridppo::engine ALIAS gridppo_engine)
target_include_directories(gridppo_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gridppo_engine SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(gridppo_engine PUBLIC TBB::tbb PRIVATE PNG::PNG nlohmann_json::nlohmann_json fmt::fmt gridppo_flags)
target_compile_features(gridppo_engine PUBLIC cxx_std_20)
