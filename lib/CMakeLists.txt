add_library(massx_core
  src/roots.cpp
  src/cw.cpp
  src/frames.cpp
  src/throw.cpp
  src/exchange.cpp
  src/drift_stop.cpp
  src/validity.cpp
  src/nlp.cpp
  src/optimize.cpp
  src/error_budget.cpp
  src/scenario.cpp
  src/report.cpp
  src/sweep.cpp
)
target_include_directories(massx_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(massx_core PUBLIC cxx_std_20)
target_link_libraries(massx_core
  PUBLIC Eigen3::Eigen
  PRIVATE NLopt::nlopt nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(massx_core PRIVATE MASSX_VERSION="${PROJECT_VERSION}")
