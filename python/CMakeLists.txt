# The Python module massx (module.cpp): the subcommands through the library's command layer and
# the vectorised CW blocks. It lands in build/<preset>/python/ with its stubs (massx.pyi), and
# `cmake --install` puts both in the Debian Python's dist-packages under the prefix
# (/usr/local/lib/python3.11/dist-packages by default, on Debian's sys.path).
find_package(pybind11_json REQUIRED)
pybind11_add_module(massx_python module.cpp)
set_target_properties(massx_python PROPERTIES
  OUTPUT_NAME massx
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_compile_features(massx_python PRIVATE cxx_std_20)
target_link_libraries(massx_python PRIVATE massx_core pybind11_json)
target_compile_definitions(massx_python PRIVATE MASSX_VERSION="${PROJECT_VERSION}")
configure_file(massx.pyi ${CMAKE_BINARY_DIR}/python/massx.pyi COPYONLY)

set(MASSX_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS massx_python LIBRARY DESTINATION ${MASSX_PYTHON_INSTALL_DIR})
install(FILES massx.pyi DESTINATION ${MASSX_PYTHON_INSTALL_DIR})
