# The Python module `uuvmpc` (pybind11, Debian's pybind11-dev and python3-dev): a new top-level
# consumer of the library (uuvmpc::uuvmpc), like the command line. Built into
# build/<preset>/python/ (PYTHONPATH=build/default/python), installed by `cmake --install` into
# <prefix>/${UUVMPC_PYTHON_INSTALL_DIR}.
pybind11_add_module(uuvmpc_python MODULE uuvmpc_module.cpp qp_binding.cpp)
set_target_properties(uuvmpc_python PROPERTIES OUTPUT_NAME uuvmpc
                                               LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(uuvmpc_python PRIVATE uuvmpc::uuvmpc uuvmpc_warnings)
target_precompile_headers(uuvmpc_python PRIVATE <pybind11/pybind11.h> <pybind11/numpy.h> <toml++/toml.h>
                                                <nlohmann/json.hpp> <Eigen/Dense>)

# Relative to the install prefix: with --prefix "$HOME/.local" this is the user site directory of
# the interpreter it was built for, which that interpreter searches by itself.
set(UUVMPC_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS uuvmpc_python LIBRARY DESTINATION ${UUVMPC_PYTHON_INSTALL_DIR})

if(UUVMPC_BUILD_TESTS)
  # pytest with the interpreter the module was built for (Debian's python3-pytest, python3-numpy,
  # python3-matplotlib); the tests find the module, the data files and the CLI through the environment.
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    LABELS python
    TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;UUVMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};UUVMPC_CLI=$<TARGET_FILE:uuvmpc>")
endif()
