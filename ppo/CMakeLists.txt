# ppo: the PPO/OPPO+ learner and everything around it (normalization, schedules, presets, evaluation).
add_library(gridppo_ppo INTERFACE)
add_library(gridppo::ppo ALIAS gridppo_ppo)
target_include_directories(gridppo_ppo INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gridppo_ppo INTERFACE gridppo::engine gridppo::nn)
