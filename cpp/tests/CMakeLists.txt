# The C++ property tests: every registered model (conica/registry.hpp) runs
# through the same typed GoogleTest suites. Ceres is used only for ceres::Jet,
# the automatic differentiation the analytic Jacobians are checked against.
find_package(GTest REQUIRED)
find_package(Ceres REQUIRED)
include(GoogleTest)

# One executable, a few translation units (one per property) so that -j2
# compiles them in parallel and each stays small.
add_executable(conica_model_tests
  round_trip_test.cpp
  validity_test.cpp
  jacobian_numeric_test.cpp
  jacobian_jet_test.cpp
  edge_case_test.cpp
  golden_test.cpp
  float_test.cpp)
target_link_libraries(conica_model_tests PRIVATE conica::conica conica_test_fixtures GTest::gtest_main Ceres::ceres)
target_compile_options(conica_model_tests PRIVATE
  ${CONICA_WARNINGS})

gtest_discover_tests(conica_model_tests DISCOVERY_TIMEOUT 60)
add_subdirectory(calib)
add_subdirectory(geometry)

# The iterative unprojections (ucmd, pinhole, kb4) where their solvers change
# strategy: far out, next to the fold, with Jet parameters.
target_sources(conica_model_tests PRIVATE iterative_unproject_test.cpp)

# The batch API (conica/batch.hpp) against the scalar models, per instruction
# set, bit for bit (hence CONICA_EXACT_FP): its own small executable, no Ceres.
add_executable(conica_batch_tests batch_test.cpp)
target_link_libraries(conica_batch_tests PRIVATE conica::conica conica_test_fixtures GTest::gtest_main)
target_compile_options(conica_batch_tests PRIVATE ${CONICA_WARNINGS} ${CONICA_EXACT_FP})
gtest_discover_tests(conica_batch_tests DISCOVERY_TIMEOUT 60)
