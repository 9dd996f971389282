add_executable(massx main.cpp)
target_link_libraries(massx PRIVATE massx_core CLI11::CLI11)
target_compile_definitions(massx PRIVATE MASSX_VERSION="${PROJECT_VERSION}")
