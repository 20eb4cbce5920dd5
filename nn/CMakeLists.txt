# nn: a small float32 MLP library on Eigen (one column per sample), Adam, safetensors checkpoints.
# Explicit sources: adding a file is a reviewed change to this list, not a side effect of a glob.
add_library(gridppo_nn
  activation.cc actor_critic.cc adam.cc atomic_file.cc categorical.cc clip_grad_norm.cc dense_backward.cc dense_bf16.cc
  dense_forward.cc init.cc input_rows.cc linear.cc mlp.cc parameter_io.cc precision.cc safetensors.cc user_file.cc)
add_library(gridppo::nn ALIAS gridppo_nn)
# The bf16 kernels are compiled for another instruction set (a target pragma) and mirror dense_forward.cc's panel
# names: in a unity build (the sanitizer presets) they stay a translation unit of their own.
set_source_files_properties(dense_bf16.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(gridppo_nn PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(gridppo_nn PROPERTIES EXPORT_NAME nn)
target_include_directories(gridppo_nn SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(gridppo_nn PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB gridppo_flags)
target_compile_features(gridppo_nn PUBLIC cxx_std_20)
