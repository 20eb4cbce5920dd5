# engine: structure-of-arrays batch of RobotToExit grids, stepped by TBB workers.
add_library(gridppo_engine
  env_config.cc
)
add_library(gridppo::engine ALIAS gridppo_engine)
target_include_directories(gridppo_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gridppo_engine SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(gridppo_engine PUBLIC TBB::tbb PRIVATE gridppo_flags)
target_compile_features(gridppo_engine PUBLIC cxx_std_20)
