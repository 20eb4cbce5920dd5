# engine: structure-of-arrays batch of RobotToExit and Minigrid-task grids, stepped by TBB workers; generic
# lock-free slot ring; rendering.
# Explicit sources: adding a file is a reviewed change to this list, not a side effect of a glob.
add_library(gridppo_engine
  batched_env.cc cell_kernel.cc cell_view.cc check.cc env_config.cc grid_batch.cc layout.cc mission.cc obs_encoder.cc
  parallel_for.cc render.cc host_probe.cc shortest_path.cc state_check.cc step.cc slot_ring.cc task.cc task_layout.cc
  trace.cc worker_team.cc
  # The task families (tasks/README.md): one layout generator per family (tasks/layouts, the RoomGrid ones in
  # tasks/room_grid); the rules of the overridden steps are headers (tasks/rules).
  tasks/layouts/crossing.cc tasks/layouts/dist_shift.cc tasks/layouts/door_key.cc tasks/layouts/dynamic_obstacles.cc
  tasks/layouts/empty.cc tasks/layouts/fetch.cc tasks/layouts/four_rooms.cc tasks/layouts/go_to_door.cc
  tasks/layouts/go_to_object.cc tasks/layouts/lava_gap.cc tasks/layouts/locked_room.cc tasks/layouts/memory.cc
  tasks/layouts/multi_room.cc tasks/layouts/playground.cc tasks/layouts/put_near.cc tasks/layouts/red_blue_doors.cc
  tasks/room_grid/key_corridor.cc tasks/room_grid/obstructed_maze.cc tasks/room_grid/room_grid.cc
  tasks/room_grid/unlock.cc tasks/room_grid/unlock_pickup.cc)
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
