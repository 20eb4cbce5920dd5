# One GoogleTest executable per module; each reads ../shared through GRIDPPO_SHARED_DIR.
add_library(gridppo_test_support INTERFACE)
target_compile_definitions(gridppo_test_support INTERFACE GRIDPPO_SHARED_DIR="${GRIDPPO_SHARED_DIR}")
target_link_libraries(gridppo_test_support INTERFACE GTest::gtest GTest::gtest_main)
foreach(module engine nn ppo tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
