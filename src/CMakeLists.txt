# One static library per layer; a layer links only the layers below it:
#   core  <-  model, qp, analysis  <-  sim (model), control (model, qp)  <-  study  <-  io  <-  app
# (tests/architecture/layering_test.cpp checks the includes against this order).
#
# uuvmpc_layer(name DEPS ...) also makes the layer part of the installed library: its headers
# (src/uuvmpc/<name>/*.hpp) go to include/uuvmpc/<name>/, the archive to lib/, the target into
# the exported package as uuvmpc::<name>, and the umbrella target uuvmpc::uuvmpc links it. A new
# layer needs nothing else here (add its headers to uuvmpc/uuvmpc.hpp).

# The umbrella: every library layer, what a consumer links (`uuvmpc::uuvmpc`). Its own name is
# uuvmpc_library because `uuvmpc` is the command line; it is exported as uuvmpc::uuvmpc.
add_library(uuvmpc_library INTERFACE)
add_library(uuvmpc::uuvmpc ALIAS uuvmpc_library)
set_target_properties(uuvmpc_library PROPERTIES EXPORT_NAME uuvmpc)
target_include_directories(uuvmpc_library INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS uuvmpc_library EXPORT uuvmpcTargets)
install(FILES uuvmpc/uuvmpc.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/uuvmpc)

function(uuvmpc_layer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uuvmpc/${name}/*.cpp)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uuvmpc/${name}/*.hpp)
  add_library(uuvmpc_${name} STATIC ${sources})
  add_library(uuvmpc::${name} ALIAS uuvmpc_${name})
  # Position-independent, so that shared consumers (the Python module, python/) can link it.
  set_target_properties(uuvmpc_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(uuvmpc_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # Eigen's run-time allocation guard, in every translation unit alike (it changes Eigen's inline
  # functions), so that tests can prove that real-time paths allocate nothing
  # (Eigen::internal::set_is_malloc_allowed(false)): a usage requirement of every layer, hence of
  # everything that links one, installed consumers included. The presets keep assertions on (no
  # NDEBUG), which the guard needs.
  target_compile_definitions(uuvmpc_${name} PUBLIC EIGEN_RUNTIME_NO_MALLOC)
  target_link_libraries(uuvmpc_${name} PUBLIC Eigen3::Eigen ${ARG_DEPS} PRIVATE $<BUILD_INTERFACE:uuvmpc_warnings>)
  target_link_libraries(uuvmpc_library INTERFACE uuvmpc_${name})
  set_property(GLOBAL APPEND PROPERTY UUVMPC_LAYERS ${name})
  install(TARGETS uuvmpc_${name} EXPORT uuvmpcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/uuvmpc/${name})
endfunction()

uuvmpc_layer(core DEPS fmt::fmt)
uuvmpc_layer(model DEPS uuvmpc::core)
uuvmpc_layer(qp DEPS uuvmpc::core)
uuvmpc_layer(analysis DEPS uuvmpc::core)
uuvmpc_layer(sim DEPS uuvmpc::model)
uuvmpc_layer(control DEPS uuvmpc::model uuvmpc::qp fmt::fmt)
uuvmpc_layer(study DEPS uuvmpc::sim uuvmpc::control uuvmpc::analysis fmt::fmt)
uuvmpc_layer(io DEPS uuvmpc::study tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json fmt::fmt)

# The configuration and output layer includes toml++, nlohmann-json and fmt in every file.
target_precompile_headers(uuvmpc_io PRIVATE <toml++/toml.h> <nlohmann/json.hpp> <fmt/format.h> <Eigen/Dense>)

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uuvmpc/app/*.cpp)
add_executable(uuvmpc ${app_sources})
target_link_libraries(uuvmpc PRIVATE uuvmpc::io CLI11::CLI11 uuvmpc_warnings)
# Every subcommand's file includes CLI11, nlohmann-json, fmt and Eigen: parse them once.
target_precompile_headers(uuvmpc PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <Eigen/Dense>)
# The build tree mirrors an install prefix: build/<preset>/bin/uuvmpc finds its data files in
# ../share/uuvmpc (app/data_dir.cpp), where the root CMakeLists.txt links the source tree's.
set_target_properties(uuvmpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
install(TARGETS uuvmpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
