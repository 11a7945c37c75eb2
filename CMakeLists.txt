cmake_minimum_required(VERSION 3.18)
project(conica VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# The batch calls (conica/batch.hpp) split large batches across std::threads.
find_package(Threads REQUIRED)

# Our own code compiles without warnings: every target of this project adds
# CONICA_WARNINGS (third-party headers come in as system includes).
option(CONICA_WERROR "Treat warnings in conica's own code as errors" ON)
set(CONICA_WARNINGS $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra $<$<BOOL:${CONICA_WERROR}>:-Werror>>)

# The batch kernels (conica/batch.hpp) give the scalar models' results bit
# for bit where the scalar code is compiled without fused multiply-adds: so it
# is on x86-64 by default, but GCC contracts by default where the target has
# FMA (AArch64, -march=native). The targets that check or promise that
# agreement (the Python module and the batch tests) compile with this.
set(CONICA_EXACT_FP $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

# The header-only core.
add_library(conica INTERFACE)
add_library(conica::conica ALIAS conica)
# conica::core is its name once installed (find_package(conica)); the alias
# lets a project that add_subdirectory()s this tree use the same name.
add_library(conica::core ALIAS conica)
set_target_properties(conica PROPERTIES EXPORT_NAME core)
target_include_directories(conica INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(conica INTERFACE Eigen3::Eigen Threads::Threads)

# The calibration solver on Ceres: a compiled library, so that the core above
# stays header-only and free of Ceres.
find_package(Ceres 2.1 REQUIRED)
add_library(conica_calib STATIC
  cpp/src/calib/covariance.cpp
  cpp/src/calib/problem.cpp
  cpp/src/calib/robust_fit.cpp
  cpp/src/calib/solve.cpp
  cpp/src/calib/validate.cpp)
add_library(conica::calib ALIAS conica_calib)
target_link_libraries(conica_calib PUBLIC conica Ceres::ceres)
target_compile_options(conica_calib PRIVATE ${CONICA_WARNINGS})
set_target_properties(conica_calib PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME calib)

# `cmake --install`: the headers, the solver library and the package files of
# find_package(conica) (cmake/conicaConfig.cmake.in). Not in the wheel build,
# whose install step must hold only the Python module.
if(NOT SKBUILD)
  include(cmake/install.cmake)
endif()

option(CONICA_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(CONICA_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)

if(SKBUILD)
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(nanobind CONFIG REQUIRED)
  # NOMINSIZE: nanobind defaults to -Os, which turns sqrt into a libm call and
  # halves batch throughput (measured: EUCM unproject 48 -> 12 ns/point).
  nanobind_add_module(_core NB_STATIC NOMINSIZE cpp/python/module.cpp cpp/python/calib_bindings.cpp
    cpp/python/geometry_bindings.cpp)
  target_link_libraries(_core PRIVATE conica conica_calib)
  target_compile_options(_core PRIVATE ${CONICA_WARNINGS} ${CONICA_EXACT_FP})
  install(TARGETS _core LIBRARY DESTINATION conica)
endif()

# tests/fixtures/models.json, the per-model fixtures both test suites read
# (cpp/tests/fixtures.hpp); the model benchmarks take a camera from it for a
# model without a published one. Read at run time: editing it needs no rebuild.
if(CONICA_BUILD_TESTS OR CONICA_BUILD_BENCHMARKS)
  add_library(conica_test_fixtures INTERFACE)
  target_include_directories(conica_test_fixtures INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/tests)
  target_compile_definitions(conica_test_fixtures INTERFACE
    CONICA_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/tests/fixtures/models.json")
  target_link_libraries(conica_test_fixtures INTERFACE Eigen3::Eigen)
endif()

if(CONICA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(cpp/tests)
endif()

if(CONICA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
