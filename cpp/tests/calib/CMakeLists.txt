# Tests of the calibration solver (conica::calib, cpp/src/calib): every
# registered model through the same typed suites, data generated with the
# model core (no images).
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(conica_calib_tests
  transforms_test.cpp
  corner_cost_test.cpp
  solve_recovery_test.cpp
  solve_options_test.cpp
  solve_errors_test.cpp
  robust_fit_test.cpp
  solve_rig_test.cpp
  camera_cache_test.cpp)
target_link_libraries(conica_calib_tests PRIVATE conica::calib conica_test_fixtures GTest::gtest_main)
target_compile_options(conica_calib_tests PRIVATE ${CONICA_WARNINGS})

gtest_discover_tests(conica_calib_tests DISCOVERY_TIMEOUT 60)
