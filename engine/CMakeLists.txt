# engine: structure-of-arrays batch of RobotToExit and Minigrid-task grids, stepped by TBB workers; generic
# lock-free slot ring; rendering.
# Explicit sources: adding a file is a reviewed change to this list, not a side effect of a glob.
add_library(gridppo_engine
  batched_env.cc cell_kernel.cc cell_view.cc check.cc env_config.cc grid_batch.cc layout.cc mission.cc obs_encoder.cc
  parallel_for.cc render.cc host_probe.cc shortest_path.cc state_check.cc step.cc slot_ring.cc task.cc task_layout.cc
  trace.cc worker_team.cc
  # The task families (tasks/README.md): one layout generator per family, one header of rules per overridden step.
  tasks/crossing.cc tasks/dist_shift.cc tasks/door_key.cc tasks/dynamic_obstacles.cc
  tasks/empty.cc tasks/fetch.cc tasks/four_rooms.cc tasks/go_to_door.cc tasks/go_to_object.cc tasks/key_corridor.cc
  tasks/lava_gap.cc tasks/locked_room.cc tasks/memory.cc tasks/multi_room.cc tasks/obstructed_maze.cc
  tasks/playground.cc tasks/put_near.cc tasks/red_blue_doors.cc tasks/room_grid.cc tasks/unlock.cc tasks/unlock_pickup.cc)
add_library(gridppo::engine ALIAS gridppo_engine)
target_include_directories(gridppo_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(gridppo_engine PROPERTIES EXPORT_NAME engine)
target_include_directories(gridppo_engine SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(gridppo_engine PUBLIC TBB::tbb PRIVATE PNG::PNG nlohmann_json::nlohmann_json fmt::fmt gridppo_flags)
target_compile_features(gridppo_engine PUBLIC cxx_std_20)
# Minigrid's reward 1 - 0.9 * (t / max_steps) is a Python double expression: a fused multiply-add rounds once
# instead of twice and differs in the last bit for about a third of the step counts, so both step kernels forbid it.
set_source_files_properties(cell_kernel.cc shortest_path.cc step.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
