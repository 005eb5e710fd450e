include(GoogleTest)

# One test program per layer (tests/<layer>/*_test.cpp), so that a layer's tests build
# against that layer and what it needs only: DEPS names the layer and the support libraries of
# its layer and below (tests/support/CMakeLists.txt). The folders mirror src/uuvmpc/, and
# tests/architecture/layering_test.cpp checks that a test includes nothing from above its layer.
function(uuvmpc_tests layer)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(uuvmpc_${layer}_tests ${sources})
  target_include_directories(uuvmpc_${layer}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Eigen for the precompiled header below, in the programs of no layer too.
  target_link_libraries(uuvmpc_${layer}_tests PRIVATE ${ARG_DEPS} uuvmpc_test_common Eigen3::Eigen
                                                      GTest::gtest GTest::gtest_main uuvmpc_warnings)
  # Tests find the project's own data files (vehicles/, scenarios/) and the CLI through these.
  target_compile_definitions(uuvmpc_${layer}_tests PRIVATE
    UUVMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UUVMPC_CLI_PATH="$<TARGET_FILE:uuvmpc>")
  # Build time (CI runs on 2 cores): every test file includes GoogleTest and Eigen, so they are
  # precompiled once per program; and the test programs carry line tables only (-g1), not full
  # debug information, which cut a test file's compile time by about a quarter. The library and
  # the CLI keep the preset's -g; the `debug` preset builds the tests with everything.
  target_precompile_headers(uuvmpc_${layer}_tests PRIVATE <gtest/gtest.h> <Eigen/Dense> <string> <vector>)
  target_compile_options(uuvmpc_${layer}_tests PRIVATE $<$<CONFIG:RelWithDebInfo>:-g1>)
  if(layer STREQUAL "app")
    add_dependencies(uuvmpc_${layer}_tests uuvmpc)  # the app tests run the CLI itself
  endif()
  # Parameterised cases are named by their INSTANTIATE_TEST_SUITE_P name generators
  # (tests/support/test_names.hpp). NO_PRETTY_VALUES keeps CMake (3.25) from appending
  # GoogleTest's "# GetParam() = ..." comment, a byte dump for structs, to such names.
  # Each test carries its layer as a label (ctest -L qp), so that a subset can be run by layer
  # (the sanitizer stage of CI, scripts/sanitize.sh --ci).
  gtest_discover_tests(uuvmpc_${layer}_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES LABELS ${layer})
endfunction()

uuvmpc_tests(architecture)
uuvmpc_tests(model DEPS uuvmpc::model uuvmpc_test_vehicles)
uuvmpc_tests(qp DEPS uuvmpc::qp uuvmpc_test_support)
uuvmpc_tests(analysis DEPS uuvmpc::analysis)
uuvmpc_tests(sim DEPS uuvmpc::sim uuvmpc_test_vehicles)
uuvmpc_tests(control DEPS uuvmpc::control uuvmpc_test_vehicles uuvmpc_test_support)
uuvmpc_tests(study DEPS uuvmpc::study uuvmpc_test_vehicles uuvmpc_test_support)
uuvmpc_tests(io DEPS uuvmpc::io uuvmpc_test_vehicles uuvmpc_test_support)
uuvmpc_tests(app DEPS uuvmpc::io uuvmpc_test_vehicles uuvmpc_test_support)

# Cross-checks against an outside solver (no layer's; tests/crosscheck/): the nonlinear MPC's
# SQP against IPOPT on the same optimal control problem. Built only when IPOPT is found
# (Debian's coinor-libipopt-dev, which scripts/bootstrap.sh installs, so CI always runs it).
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
endif()
if(IPOPT_FOUND)
  uuvmpc_tests(crosscheck DEPS uuvmpc::control uuvmpc::sim uuvmpc_test_vehicles PkgConfig::IPOPT)
else()
  message(STATUS "IPOPT not found (pkg-config ipopt): tests/crosscheck/ is not built")
endif()

# The installed package, as an outside project sees it: install this build into a temporary
# prefix, then configure, build and run examples/ against it (find_package(uuvmpc CONFIG REQUIRED)
# only). Uses the same generator, compiler, flags and compiler launcher as this build.
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type)
add_test(NAME install.find_package_examples
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DEXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 "-DCXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DCXX_FLAGS_CONFIG=${CMAKE_CXX_FLAGS_${build_type}}"
                 -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/find_package_examples.cmake)
set_tests_properties(install.find_package_examples PROPERTIES LABELS install TIMEOUT 600)

# The umbrella header <uuvmpc/uuvmpc.hpp> names every header of every library layer.
get_property(layers GLOBAL PROPERTY UUVMPC_LAYERS)
string(REPLACE ";" "," layers "${layers}")
add_test(NAME install.umbrella_header
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DLAYERS=${layers}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/umbrella_header.cmake)
set_tests_properties(install.umbrella_header PROPERTIES LABELS install)

# A real single-node Slurm on localhost (munged, slurmctld, slurmd from Debian's munge and
# slurm-wlm, started in a temporary folder): a 4-shard campaign through scripts/slurm-campaign.sh,
# merged, against the local run. Skips (exit 77) only when the tools are missing or the daemons
# cannot start; its own waits end well before the TIMEOUT, and it stops its daemons on any exit.
add_test(NAME slurm.campaign_4_shards
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_campaign_test.sh $<TARGET_FILE:uuvmpc> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.campaign_4_shards PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300)
