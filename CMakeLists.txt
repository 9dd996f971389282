cmake_minimum_required(VERSION 3.25)
project(massx VERSION 0.1.0 LANGUAGES CXX)

option(MASSX_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MASSX_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(MASSX_BUILD_FUZZ "Build the libFuzzer harnesses (clang; scripts/fuzz.sh)" OFF)

set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt 2.7 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)

# The Python module (python/): on when pybind11 is found. It is built for Debian's python3
# (/usr/bin/python3, where numpy and the other Debian packages are), not a python3 that comes
# first on PATH (e.g. pyenv's): override with -DPython_EXECUTABLE=...
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
option(MASSX_BUILD_PYTHON "Build the Python module massx (python/; needs pybind11)" ${pybind11_FOUND})

add_compile_options(-Wall -Wextra -Wpedantic)

add_subdirectory(lib)
add_subdirectory(app)
if(MASSX_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(MASSX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MASSX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MASSX_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
