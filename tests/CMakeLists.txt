find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)
include(GoogleTest)

set(MASSX_UNIT_TESTS cw_test frames_test throw_test exchange_test drift_stop_test drift_stop_property_test slice_test roots_test validity_test safety_test report_test truth_test flight_test optimize_test nlp_test error_budget_test campaign_test keep_test scenario_test command_table_test implicit_curve_test exchange_equality_test
    integration_test)
foreach(t IN LISTS MASSX_UNIT_TESTS)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE massx_core GTest::gtest_main Boost::headers)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60)
endforeach()

# the keep test replays the bundled configs/campaign-keep.json
target_compile_definitions(keep_test PRIVATE MASSX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(command_table_test PRIVATE MASSX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

include(cli.cmake)

# The paper's printed numbers, as a regression (scripts/paper_table.py, tests/data/paper.json).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
include(lint.cmake) # issue 24: sizes, the renderer computes nothing, exit codes
add_test(NAME paper.table COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/paper_table.py
         --massx $<TARGET_FILE:massx> --root ${PROJECT_SOURCE_DIR})
# The regression must be able to fail: a root moved by 1e-4 (twice its printed precision).
add_test(NAME paper.table_detects_a_perturbation
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/paper_table.py
         --massx $<TARGET_FILE:massx> --root ${PROJECT_SOURCE_DIR} "--perturb=root 1: s = u/2=1e-4")
set_tests_properties(paper.table_detects_a_perturbation PROPERTIES WILL_FAIL TRUE)

# The figures: every kind rendered and checked (needs matplotlib: Debian's python3-matplotlib).
find_program(MASSX_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MASSX_DEBIAN_PYTHON)
  set(MASSX_DEBIAN_PYTHON ${Python3_EXECUTABLE})
endif()
add_test(NAME figures.render COMMAND ${MASSX_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_figures.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR})
# Every error path of scripts/plot.py (exit 2, one line, no traceback, nothing written), and what
# the keep and sweep figures promise (all the data, the frame's directions, log axes).
add_test(NAME figures.errors COMMAND ${MASSX_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plot_errors_test.py
         ${PROJECT_SOURCE_DIR})

# massx sweep end to end: --jobs, --shard, kill and --resume, bad points.
add_test(NAME sweep.end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:massx>)

# Determinism: every command twice on every scenario, and the Monte Carlo over thread counts.
add_test(NAME determinism.all_commands COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/determinism_test.sh
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR}/configs)

# Issue 10 through the command line: roots, windows, shortfalls, warnings, unit hints.
add_test(NAME cli.safety COMMAND ${MASSX_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli_safety_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR}/configs)
add_test(NAME cli.trust COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_trust_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR}/configs)

# Issue 23: every output of a plan (report, CSV, OEM) is the one flight; a missed catch loses the
# payload; --dv flies a given throw.
add_test(NAME cli.quickstart COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_quickstart_test.py
         $<TARGET_FILE_DIR:massx> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.infeasible COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_infeasible_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.workflow COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_workflow_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR})
# Issue 25 item 2: the keep report's verdict, faces, what to change, exit codes.
add_test(NAME cli.keep COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_keep_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR})
# Issue 25 item 11: the conditioning of throws, its bound and the retarget's cause.
add_test(NAME cli.conditioning COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_conditioning_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.flight COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_flight_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR}/configs)

# Issue 11: the CLI and a one-point sweep give the same report for every subcommand and scenario.
add_test(NAME cli.same_as_sweep COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR}/configs)

# Issue 12: docs/truth.md's table is what massx truth gives now.
add_test(NAME truth.table COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/truth_table.py
         --massx $<TARGET_FILE:massx> --root ${PROJECT_SOURCE_DIR} --check)

# Issue 15: import massx against the CLI (python/tests/test_massx.py), with Debian's python3 and
# pytest (python3-pytest). In a sanitizer build (the debug preset, which CI runs) the extension
# carries ASan + UBSan but python3 does not: the runtimes are preloaded (the ASan runtime must
# come first in the process) and leak detection is off for this test only, since CPython keeps
# its interpreter state alive at exit; the other sanitizer checks stay on and halt the test.
if(MASSX_BUILD_PYTHON)
  set(MASSX_PYTEST_ENV "MASSX_CLI=$<TARGET_FILE:massx>" "MASSX_ROOT=${PROJECT_SOURCE_DIR}"
      "PYTHONPATH=$<TARGET_FILE_DIR:massx_python>")
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE MASSX_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                    OUTPUT_VARIABLE MASSX_LIBUBSAN OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND MASSX_PYTEST_ENV "LD_PRELOAD=${MASSX_LIBASAN}:${MASSX_LIBUBSAN}"
         "ASAN_OPTIONS=detect_leaks=0:halt_on_error=1:abort_on_error=1")
  endif()
  add_test(NAME python.pytest COMMAND ${MASSX_DEBIAN_PYTHON} -m pytest -q -p no:cacheprovider
           ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${MASSX_PYTEST_ENV}" TIMEOUT 1800)
endif()
