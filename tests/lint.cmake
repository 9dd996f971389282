# Issue 24's checks of the code itself (label lint) and of the command line's exit codes.
# Included from tests/CMakeLists.txt after find_package(Python3).

# No function over 150 lines, no class over 300 (scripts/check-sizes.py; also in scripts/lint.sh),
# and the scanner on its known cases.
add_test(NAME lint.sizes COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-sizes.py
         --root ${PROJECT_SOURCE_DIR})
add_test(NAME lint.sizes_self_test COMMAND ${Python3_EXECUTABLE}
         ${PROJECT_SOURCE_DIR}/scripts/check-sizes.py --self-test)
set_tests_properties(lint.sizes lint.sizes_self_test PROPERTIES LABELS lint)

# The renderer computes nothing: report.cpp (and any render*.cpp) of massx_core call no root
# finder, integrator or optimizer (tests/check_renderer.py reads their symbols). The check on a
# unit that only formats passes, and on one that calls safety() and find_roots() fails.
set(MASSX_NM ${CMAKE_NM})
if(NOT MASSX_NM)
  set(MASSX_NM nm)
endif()
add_library(lint_format_only OBJECT lint/format_only.cpp)
add_library(lint_computes OBJECT lint/computes.cpp)
target_link_libraries(lint_format_only PRIVATE massx_core)
target_link_libraries(lint_computes PRIVATE massx_core)
set(MASSX_CHECK_RENDERER ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_renderer.py --nm ${MASSX_NM})
add_test(NAME lint.renderer COMMAND ${MASSX_CHECK_RENDERER} "--objects=$<TARGET_OBJECTS:massx_core>")
add_test(NAME lint.renderer_accepts_formatting COMMAND ${MASSX_CHECK_RENDERER}
         "--objects=$<TARGET_OBJECTS:lint_format_only>" --units "format_only")
add_test(NAME lint.renderer_rejects_computing COMMAND ${MASSX_CHECK_RENDERER}
         "--objects=$<TARGET_OBJECTS:lint_computes>" --units "computes")
# (its exit code is 1; the test passes when both calls are named, which is printed only then)
set_tests_properties(lint.renderer_rejects_computing PROPERTIES PASS_REGULAR_EXPRESSION
  "calls massx::find_roots\\(.*calls massx::safety\\(.*check_renderer: 2 calls from rendering units")
set_tests_properties(lint.renderer lint.renderer_accepts_formatting lint.renderer_rejects_computing
                     PROPERTIES LABELS lint)

# A user's value exits 0, 1 or 2, never 3 (tests/cli_exit_codes_test.py): the fuzz corpus, the
# bad inputs, every option out of range and mutants of the bundled scenarios. A sanitizer build
# (CI's debug preset, 2 cores) runs a seeded sample, to stay within about 3 minutes.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  set(MASSX_EXIT_CODE_SAMPLE --max-scenario-runs 300 --mutant-runs 300)
else()
  set(MASSX_EXIT_CODE_SAMPLE --mutant-runs 3000)
endif()
add_test(NAME cli.exit_codes COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_exit_codes_test.py
         $<TARGET_FILE:massx> ${PROJECT_SOURCE_DIR} --jobs 2 ${MASSX_EXIT_CODE_SAMPLE})
set_tests_properties(cli.exit_codes PROPERTIES TIMEOUT 900 PROCESSORS 2)
