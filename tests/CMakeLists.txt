# One GoogleTest executable per module; each reads ../shared through GRIDPPO_SHARED_DIR.
add_library(gridppo_test_support INTERFACE)
target_compile_definitions(gridppo_test_support INTERFACE GRIDPPO_SHARED_DIR="${GRIDPPO_SHARED_DIR}")
target_include_directories(gridppo_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})  # temp_path.h
target_link_libraries(gridppo_test_support INTERFACE GTest::gtest GTest::gtest_main)
# Under ASan, every test (and every gridppo process a test starts) reads the leak suppressions, and does not list the
# ones it used on stderr, which the CLI tests compare whole.
set(sanitizer_env "")
# Sanitizer builds compile the test programs' own files at -O0 (the libraries they test keep -O1): code generation
# was 70% of a test batch's compile time there, -O0 takes 40-45% off it (86 -> 53 s for nn's first batch under
# ASan), and the tests spend their time in the libraries. GCC forms no FMAs at -O1 either, so test-side arithmetic
# rounds the same.
set(sanitizer_test_options "")
if(NOT GRIDPPO_SANITIZE STREQUAL "")
  set(sanitizer_test_options -O0)
endif()
if(GRIDPPO_SANITIZE STREQUAL "address")
  set(sanitizer_env ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
endif()
# <module>_tests: the listed tests/<module>/*_test.cc in one GoogleTest executable linked with `lib`, labelled
# <module>. Usage: gridppo_module_tests(module lib a_test.cc b_test.cc ...).
function(gridppo_module_tests module lib)
  add_executable(${module}_tests ${ARGN})
  target_link_libraries(${module}_tests PRIVATE ${lib} gridppo_test_support gridppo_flags)
  target_compile_options(${module}_tests PRIVATE ${sanitizer_test_options})
  # GoogleTest's header is parsed once per test program, not once per test file (CI builds the tests three times).
  target_precompile_headers(${module}_tests PRIVATE <gtest/gtest.h>)
  # Test files compile in batches (one translation unit per batch): their shared headers (GoogleTest, Eigen, the
  # project's) are parsed once per batch. So a file's helpers need names no other test file uses.
  set_target_properties(${module}_tests PROPERTIES UNITY_BUILD ON)
  # ctest -j starts the higher COST first. A fresh clone has no timings of an earlier run, so without this the
  # end-to-end tests of tools/ (the longest) started last and the slowest ran alone for two minutes under ASan.
  set(cost 0)
  if(module STREQUAL "tools")
    set(cost 2)
  elseif(module STREQUAL "ppo")
    set(cost 1)
  endif()
  gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module} COST ${cost} ${sanitizer_env})
endfunction()

# Every concurrent path in one program, for the TSan stage: the lock-free protocols (slot ring, versioned store), the
# parallel loops' two back ends and the worker team, the batched env and the cell kernel stepped on 1 and 2 threads, sync training and
# evaluation on 1 and 2 threads, the update's minibatch shards on worker threads, and the actor pool with the async learner (the test preset picks these tests). In this build the loops run on std::thread (engine/parallel_for.h), which TSan sees.
if(GRIDPPO_SANITIZE STREQUAL "thread")
  add_executable(concurrency_tests engine/slot_ring_test.cc engine/parallel_for_test.cc engine/worker_team_test.cc engine/step_test.cc
                 engine/cell_kernel_test.cc ppo/policy_store_test.cc ppo/actor_pool_test.cc ppo/learner_test.cc
                 ppo/loss_test.cc ppo/rollout_test.cc)
  target_link_libraries(concurrency_tests PRIVATE gridppo::ppo gridppo_test_support gridppo_flags)
  target_compile_options(concurrency_tests PRIVATE ${sanitizer_test_options})
  target_precompile_headers(concurrency_tests PRIVATE <gtest/gtest.h>)
  set_target_properties(concurrency_tests PROPERTIES UNITY_BUILD ON)
  gtest_discover_tests(concurrency_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS concurrency)
endif()

foreach(module engine nn ppo tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# find_package(gridppo) from the installed tree, in a project of its own (not under the sanitizers, whose runtime
# the consumer would not link).
if(GRIDPPO_SANITIZE STREQUAL "")
  add_test(NAME InstallTest.ConsumerBuildsAgainstTheInstalledTree
           COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DGENERATOR=${CMAKE_GENERATOR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties(InstallTest.ConsumerBuildsAgainstTheInstalledTree PROPERTIES LABELS install TIMEOUT 600)
endif()

# pytest for the Python binding (tests/python): one ctest entry, one pytest session, so the session fixtures (a
# trained run) are made once; the package comes from the build tree.
if(GRIDPPO_PYTHON)
  add_test(NAME python
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python PROPERTIES LABELS python ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/tools/python;GRIDPPO_CLI=$<TARGET_FILE:gridppo>;GRIDPPO_SHARED_DIR=${GRIDPPO_SHARED_DIR}")
endif()
