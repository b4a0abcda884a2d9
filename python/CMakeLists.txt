# The Python module `pantilt` (pybind11 over the library: bindings.hpp), built when Debian's
# pybind11-dev and python3-dev are present (scripts/setup installs them). It goes to
# build/<preset>/python/ (importable from there: the tests set PYTHONPATH) and is installed to
# PANTILT_PYTHON_INSTALL_DIR, a folder of the prefix that the interpreter searches.
#
# The interpreter is PANTILT_PYTHON3 (Debian's, top-level CMakeLists.txt) unless
# Python3_EXECUTABLE says otherwise.
if(NOT Python3_EXECUTABLE AND PANTILT_PYTHON3)
  set(Python3_EXECUTABLE ${PANTILT_PYTHON3})
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "pantilt: no Python module (needs pybind11-dev and python3-dev)")
  return()
endif()

# NO_EXTRAS: no link-time optimisation (a serial link step of the whole module: slower builds
# for glue code).
pybind11_add_module(pantilt_python NO_EXTRAS module.cpp core.cpp io.cpp calib.cpp device.cpp sim.cpp capture.cpp)
set_target_properties(pantilt_python PROPERTIES OUTPUT_NAME pantilt LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
pantilt_glue(TARGETS pantilt_python)  # conversions only: the library it calls is optimised
target_link_libraries(pantilt_python PRIVATE pantilt_core pantilt_io pantilt_calib pantilt_pipeline pantilt_report
                                             pantilt_device pantilt_sim pantilt_render pantilt_capture pantilt_eval pantilt_view)

# Debian's python3 searches <prefix>/lib/python3.X/dist-packages for prefix /usr/local; other
# Pythons <prefix>/lib/python3.X/site-packages.
set(site site-packages)
if(Python3_SITEARCH MATCHES "dist-packages")
  set(site dist-packages)
endif()
# For the Debian package's dependency on the interpreter the module is built for.
math(EXPR next_minor "${Python3_VERSION_MINOR} + 1")
set(PANTILT_PYTHON_DEPENDS "python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}), python3 (<< ${Python3_VERSION_MAJOR}.${next_minor}), python3-numpy"
    PARENT_SCOPE)
set(PANTILT_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${site}
    CACHE STRING "Where `cmake --install` puts the Python module, relative to the prefix (or absolute)")
install(TARGETS pantilt_python LIBRARY DESTINATION ${PANTILT_PYTHON_INSTALL_DIR})
# The type stub (generated from the module by generate_stub.py and checked by the test
# Python.stub): beside the module in the build tree, where editors look, and installed as the
# stub-only package pantilt-stubs (PEP 561), where mypy looks.
configure_file(pantilt.pyi ${PROJECT_BINARY_DIR}/python/pantilt.pyi COPYONLY)
install(FILES pantilt.pyi DESTINATION ${PANTILT_PYTHON_INSTALL_DIR}/pantilt-stubs RENAME __init__.pyi)
