find_package(benchmark REQUIRED)
add_executable(bench_massx bench_massx.cpp)
target_link_libraries(bench_massx PRIVATE massx_core benchmark::benchmark)
target_compile_definitions(bench_massx PRIVATE MASSX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
