add_library(massx_core
  src/roots.cpp
  src/cw.cpp
  src/frames.cpp
  src/throw.cpp
  src/exchange.cpp
  src/drift_stop.cpp
  src/trig_forms.cpp
  src/slice.cpp
  src/validity.cpp
  src/safety.cpp
  src/truth_model.cpp
  src/flight.cpp
  src/truth.cpp
  src/oem.cpp
  src/nlp.cpp
  src/optimize.cpp
  src/error_budget.cpp
  src/campaign.cpp
  src/keep.cpp
  src/scenario.cpp
  src/reports.cpp
  src/report.cpp
  src/render_truth.cpp
  src/render_campaign.cpp
  src/commands/commands.cpp
  src/commands/propagate.cpp
  src/commands/exchange.cpp
  src/commands/drift_stop.cpp
  src/commands/optimize.cpp
  src/commands/error_budget.cpp
  src/commands/truth.cpp
  src/commands/campaign.cpp
  src/commands/sweep.cpp
  src/sweep.cpp
)
target_include_directories(massx_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(massx_core PUBLIC cxx_std_20)
target_link_libraries(massx_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers
  PRIVATE NLopt::nlopt fmt::fmt CLI11::CLI11)
if(MASSX_BUILD_PYTHON)
  # linked into the Python extension, a shared object
  set_target_properties(massx_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
target_compile_definitions(massx_core PRIVATE MASSX_VERSION="${PROJECT_VERSION}")
include(GNUInstallDirs)
install(TARGETS massx_core ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/massx DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
