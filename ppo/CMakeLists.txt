# ppo: the PPO/OPPO+ learner and everything around it (normalization, schedules, presets, evaluation).
# Explicit sources: adding a file is a reviewed change to this list, not a side effect of a glob.
add_library(gridppo_ppo
  actor_pool.cc checkpoint.cc communicator.cc config.cc config_keys.cc doing.cc elliptical_bonus.cc errors.cc
  evaluate.cc gae.cc learner.cc
  loss.cc memory_budget.cc obs_normalization.cc policy.cc policy_step.cc policy_store.cc preset_registry.cc
  progress_csv.cc progress_logger.cc
  random_stream.cc rank_moments.cc rank_slice.cc reward_scaling.cc reward_shaping.cc rollout.cc running_mean_std.cc schedule.cc state_registry.cc
  trainer.cc trajectory_slab.cc truncation.cc vec_normalize.cc)
add_library(gridppo::ppo ALIAS gridppo_ppo)

# Presets are TOML data files compiled into the library as strings (ppo/preset_registry.h); nothing is read from
# disk at run time. The list travels '|'-separated because a ';' list would split into several arguments.
set(GRIDPPO_PRESET_NAMES
  crossing-ppo.toml doorkey-ppo.toml doorkey8-ppo.toml dynamic-obstacles-ppo.toml empty-ppo.toml empty8-ppo.toml
  fourrooms-ppo.toml gotodoor-ppo.toml keycorridor-ppo.toml lavagap-ppo.toml multiroom-ppo.toml redbluedoors-ppo.toml
  unlock-ppo.toml
  phase1-vanilla.toml phase1.toml phase2.toml phase3-literal.toml phase3-published.toml phase3.toml
  phase4-literal.toml phase4-long.toml phase4-published.toml phase4.toml)
list(TRANSFORM GRIDPPO_PRESET_NAMES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/presets/ OUTPUT_VARIABLE GRIDPPO_PRESET_FILES)
string(REPLACE ";" "|" GRIDPPO_PRESET_ARG "${GRIDPPO_PRESET_FILES}")
set(GRIDPPO_PRESET_CC ${CMAKE_CURRENT_BINARY_DIR}/preset_data.cc)
add_custom_command(OUTPUT ${GRIDPPO_PRESET_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${GRIDPPO_PRESET_CC} -DPRESETS=${GRIDPPO_PRESET_ARG}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/preset_registry.cmake
  DEPENDS ${GRIDPPO_PRESET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/preset_registry.cmake
  COMMENT "Embedding ppo presets" VERBATIM)
target_sources(gridppo_ppo PRIVATE ${GRIDPPO_PRESET_CC})
target_include_directories(gridppo_ppo PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(gridppo_ppo PROPERTIES EXPORT_NAME ppo)
target_link_libraries(gridppo_ppo PUBLIC gridppo::engine gridppo::nn TBB::tbb
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json gridppo_flags)
target_compile_features(gridppo_ppo PUBLIC cxx_std_20)
# The MPI communicator is the only file that sees mpi.h: MPI's include directories and definitions go to it alone,
# and the library links MPI without taking on its usage requirements (LINK_ONLY), so every other file compiles as
# it does without MPI. communicator.cc picks the MPI world when GRIDPPO_MPI is defined.
if(GRIDPPO_MPI)
  target_sources(gridppo_ppo PRIVATE mpi_communicator.cc)
  set_source_files_properties(mpi_communicator.cc PROPERTIES INCLUDE_DIRECTORIES "${MPI_CXX_INCLUDE_DIRS}"
                              COMPILE_DEFINITIONS "${MPI_CXX_COMPILE_DEFINITIONS}")
  set_source_files_properties(communicator.cc PROPERTIES COMPILE_DEFINITIONS GRIDPPO_MPI)
  target_link_libraries(gridppo_ppo PRIVATE $<LINK_ONLY:MPI::MPI_CXX>)
endif()
