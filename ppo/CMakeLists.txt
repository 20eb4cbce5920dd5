# ppo: the PPO/OPPO+ learner and everything around it (normalization, schedules, presets, evaluation).
file(GLOB GRIDPPO_PPO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(gridppo_ppo ${GRIDPPO_PPO_SOURCES})
add_library(gridppo::ppo ALIAS gridppo_ppo)
target_include_directories(gridppo_ppo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gridppo_ppo PUBLIC gridppo::engine gridppo::nn TBB::tbb
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json gridppo_flags)
target_compile_features(gridppo_ppo PUBLIC cxx_std_20)
