# engine: structure-of-arrays batch of RobotToExit grids, stepped by TBB workers; generic lock-free slot ring; rendering.
# Explicit sources: adding a file is a reviewed change to this list, not a side effect of a glob.
add_library(gridppo_engine
  batched_env.cc check.cc env_config.cc grid_batch.cc layout.cc obs_encoder.cc render.cc shortest_path.cc step.cc
  slot_ring.cc trace.cc)
add_library(gridppo::engine ALIAS gridppo_engine)
target_include_directories(gridppo_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(gridppo_engine PROPERTIES EXPORT_NAME engine)
target_include_directories(gridppo_engine SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(gridppo_engine PUBLIC TBB::tbb PRIVATE PNG::PNG nlohmann_json::nlohmann_json fmt::fmt gridppo_flags)
target_compile_features(gridppo_engine PUBLIC cxx_std_20)
