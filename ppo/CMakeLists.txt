# ppo: the PPO/OPPO+ learner and everything around it (normalization, schedules, presets, evaluation).
file(GLOB GRIDPPO_PPO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(gridppo_ppo ${GRIDPPO_PPO_SOURCES})
add_library(gridppo::ppo ALIAS gridppo_ppo)

# Presets are TOML data files compiled into the library as strings (ppo/preset_registry.h); nothing is read from
# disk at run time. The list travels '|'-separated because a ';' list would split into several arguments.
file(GLOB GRIDPPO_PRESET_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/presets/*.toml)
string(REPLACE ";" "|" GRIDPPO_PRESET_ARG "${GRIDPPO_PRESET_FILES}")
set(GRIDPPO_PRESET_CC ${CMAKE_CURRENT_BINARY_DIR}/preset_data.cc)
add_custom_command(OUTPUT ${GRIDPPO_PRESET_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${GRIDPPO_PRESET_CC} -DPRESETS=${GRIDPPO_PRESET_ARG}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/preset_registry.cmake
  DEPENDS ${GRIDPPO_PRESET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/preset_registry.cmake
  COMMENT "Embedding ppo presets" VERBATIM)
target_sources(gridppo_ppo PRIVATE ${GRIDPPO_PRESET_CC})
target_include_directories(gridppo_ppo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gridppo_ppo PUBLIC gridppo::engine gridppo::nn TBB::tbb
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json gridppo_flags)
target_compile_features(gridppo_ppo PUBLIC cxx_std_20)
