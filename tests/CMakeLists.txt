find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)
include(GoogleTest)

set(MASSX_UNIT_TESTS cw_test frames_test throw_test exchange_test drift_stop_test optimize_test error_budget_test scenario_test
    integration_test)
foreach(t IN LISTS MASSX_UNIT_TESTS)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE massx_core GTest::gtest_main Boost::headers)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60)
endforeach()

include(cli.cmake)
