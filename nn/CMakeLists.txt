# nn: a small float32 MLP library on Eigen (one column per sample), Adam, safetensors checkpoints.
file(GLOB GRIDPPO_NN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(gridppo_nn ${GRIDPPO_NN_SOURCES})
add_library(gridppo::nn ALIAS gridppo_nn)
target_include_directories(gridppo_nn PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gridppo_nn SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(gridppo_nn PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB gridppo_flags)
target_compile_features(gridppo_nn PUBLIC cxx_std_20)
