# gridppo: batched Minigrid engine (engine/) + MLP library (nn/) -> PPO/OPPO+ learner (ppo/) -> CLI (tools/).
# Dependencies point one way: tools -> ppo -> {nn, engine}; nn and engine never see each other.
cmake_minimum_required(VERSION 3.20)
project(gridppo VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(GRIDPPO_TOP_LEVEL ON)
else()
  set(GRIDPPO_TOP_LEVEL OFF)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRIDPPO_NATIVE "Compile for this CPU (-march=native)" ON)
option(GRIDPPO_BUILD_TESTS "Build the GoogleTest suites" ${GRIDPPO_TOP_LEVEL})
option(GRIDPPO_BUILD_BENCH "Build the Google Benchmark programs" ${GRIDPPO_TOP_LEVEL})
option(GRIDPPO_WERROR "Treat warnings as errors" OFF)
option(GRIDPPO_BUILD_FUZZERS "Build the libFuzzer harnesses in tests/fuzz (clang only)" OFF)
set(GRIDPPO_SANITIZE "" CACHE STRING "Sanitizer build: '' (none), 'address' (ASan+UBSan) or 'thread' (TSan)")
set_property(CACHE GRIDPPO_SANITIZE PROPERTY STRINGS "" address thread)
# The Python binding (tools/python) is on when pybind11 and the interpreter's headers are found, except in
# sanitizer builds, where the interpreter would need the sanitizer runtime preloaded. The system interpreter comes
# first: the package is built for the python3 that has Debian's numpy and pytest, not one a version manager put on
# PATH.
if(EXISTS /usr/bin/python3 AND NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND Python_FOUND AND GRIDPPO_SANITIZE STREQUAL "")
  set(GRIDPPO_PYTHON_DEFAULT ON)
else()
  set(GRIDPPO_PYTHON_DEFAULT OFF)
endif()
option(GRIDPPO_PYTHON "Build the Python binding (tools/python)" ${GRIDPPO_PYTHON_DEFAULT})
if(GRIDPPO_PYTHON)
  # The libraries are linked into the binding's shared module too, so they are position-independent; without
  # semantic interposition (which gridppo never relies on), GCC still inlines and calls directly as it would in an
  # executable.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()
# MPI (Debian's Open MPI: libopenmpi-dev, openmpi-bin) spreads `reproduce` and `ablate` over ranks
# (ppo/communicator.h). On when found; without it every command runs as one process and --help says MPI is off.
# Only the C API is used (from C++); the deprecated C++ bindings are not linked.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(GRIDPPO_MPI "Run sweeps across MPI ranks (needs MPI, e.g. Debian's libopenmpi-dev)" ${MPI_CXX_FOUND})
if(GRIDPPO_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "GRIDPPO_MPI is ON but no MPI was found (install libopenmpi-dev, or configure with "
                      "-DGRIDPPO_MPI=OFF)")
endif()
set(GRIDPPO_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder holding golden/ and reference/ (read by the tests, never copied)")

# Release is -O3; RelWithDebInfo keeps frame pointers (for `perf record -g`) and keeps asserts on.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g -fno-omit-frame-pointer -mno-omit-leaf-frame-pointer")
# Sanitizer builds use -O1 -g1 instead: the level ASan recommends, line tables are all a report needs, and the
# Eigen-heavy sources compile in about half the time of -O2 -g (28.9 s -> 15.8 s for tests/ppo/loss_test.cc).
if(NOT GRIDPPO_SANITIZE STREQUAL "")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1 -fno-omit-frame-pointer -mno-omit-leaf-frame-pointer")
  # At -O1, GCC 12 reports bug 105593 (below) as -Wuninitialized inside Eigen's AVX-512 transposes. Only these
  # test-only builds drop the warning; Release keeps it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    string(APPEND CMAKE_CXX_FLAGS_RELWITHDEBINFO " -Wno-uninitialized")
  endif()
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(PNG REQUIRED)
find_package(GIF REQUIRED)
find_package(ZLIB REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

# Flags every gridppo target compiles with; linked PRIVATE so they never leak to users.
add_library(gridppo_flags INTERFACE)
target_compile_features(gridppo_flags INTERFACE cxx_std_20)
target_compile_options(gridppo_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unknown-pragmas)
# GCC 12's AVX-512 headers trip -Wmaybe-uninitialized on their own `__Y = __Y` placeholders wherever Eigen inlines
# them (GCC bug 105593, fixed in 13): hundreds of warnings that say nothing about our code.
target_compile_options(gridppo_flags INTERFACE
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized>)
if(GRIDPPO_WERROR)
  target_compile_options(gridppo_flags INTERFACE -Werror)
endif()
if(GRIDPPO_NATIVE)
  target_compile_options(gridppo_flags INTERFACE -march=native)
endif()
if(GRIDPPO_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(GRIDPPO_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  # Debian's libtbb is not TSan-instrumented: the parallel loops run on std::thread instead (engine/parallel_for.h),
  # so TSan checks the same loop bodies through synchronization it can see.
  add_compile_definitions(GRIDPPO_STD_THREAD_PARALLEL)
elseif(NOT GRIDPPO_SANITIZE STREQUAL "")
  message(FATAL_ERROR "GRIDPPO_SANITIZE must be '', 'address' or 'thread' (got '${GRIDPPO_SANITIZE}')")
endif()

if(GRIDPPO_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRIDPPO_BUILD_FUZZERS needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Every library is instrumented for coverage and checked by ASan+UBSan; only the harnesses link libFuzzer's main.
  # clang needs more constexpr steps for the obs encoder's compile-time tables, and reads gcc-accepted bool
  # narrowing in brace initializers as an error.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -DFUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
                      -fconstexpr-steps=100000000 -Wno-c++11-narrowing)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
add_subdirectory(engine)
add_subdirectory(nn)
add_subdirectory(ppo)
add_subdirectory(tools)
if(GRIDPPO_PYTHON)
  add_subdirectory(tools/python)
endif()

# `cmake --install` puts the libraries, their headers and the CLI under the prefix, with a package config so that
# another CMake project can `find_package(gridppo)` and link gridppo::ppo (tests/consumer builds one).
include(CMakePackageConfigHelpers)
install(TARGETS gridppo_engine gridppo_nn gridppo_ppo gridppo_flags EXPORT gridppoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS gridppo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(module engine nn ppo)
  install(DIRECTORY ${module}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${module} FILES_MATCHING PATTERN "*.h")
endforeach()
install(EXPORT gridppoTargets NAMESPACE gridppo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gridppo)
# The package config finds what the libraries link (static archives carry their private dependencies along).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gridppoConfig.cmake.in [=[
@PACKAGE_INIT@
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(TBB)
find_dependency(nlohmann_json 3.10)
find_dependency(tomlplusplus)
find_dependency(fmt)
find_dependency(PNG)
find_dependency(ZLIB)
@GRIDPPO_FIND_MPI@
include("${CMAKE_CURRENT_LIST_DIR}/gridppoTargets.cmake")
check_required_components(gridppo)
]=])
if(GRIDPPO_MPI)
  set(GRIDPPO_FIND_MPI "find_dependency(MPI COMPONENTS CXX)")
else()
  set(GRIDPPO_FIND_MPI "")
endif()
configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/gridppoConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/gridppoConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gridppo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gridppoConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gridppoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/gridppoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gridppo)

if(GRIDPPO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(GRIDPPO_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(GRIDPPO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
