# nn: a small float32 MLP library on Eigen (one column per sample).
add_library(gridppo_nn INTERFACE)
add_library(gridppo::nn ALIAS gridppo_nn)
target_include_directories(gridppo_nn INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gridppo_nn INTERFACE Eigen3::Eigen)
