add_executable(massx main.cpp)
target_link_libraries(massx PRIVATE massx_core)
include(GNUInstallDirs)
install(TARGETS massx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
