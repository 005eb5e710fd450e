# One static library per layer; a layer links only the layers below it:
#   model, qp, analysis  <-  sim (model), control (model, qp)  <-  io  <-  app
function(uuvmpc_layer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uuvmpc/${name}/*.cpp)
  add_library(uuvmpc_${name} STATIC ${sources})
  add_library(uuvmpc::${name} ALIAS uuvmpc_${name})
  target_include_directories(uuvmpc_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # Eigen's run-time allocation guard, in every translation unit alike (it changes Eigen's inline
  # functions), so that tests can prove that real-time paths allocate nothing
  # (Eigen::internal::set_is_malloc_allowed(false)): a usage requirement of every layer, hence of
  # everything that links one, installed consumers included. The presets keep assertions on (no
  # NDEBUG), which the guard needs.
  target_compile_definitions(uuvmpc_${name} PUBLIC EIGEN_RUNTIME_NO_MALLOC)
  target_link_libraries(uuvmpc_${name} PUBLIC Eigen3::Eigen ${ARG_DEPS} PRIVATE uuvmpc_warnings)
endfunction()

uuvmpc_layer(model)
uuvmpc_layer(qp)
uuvmpc_layer(analysis)
uuvmpc_layer(sim DEPS uuvmpc::model)
uuvmpc_layer(control DEPS uuvmpc::model uuvmpc::qp fmt::fmt)
uuvmpc_layer(io DEPS uuvmpc::model uuvmpc::sim uuvmpc::control uuvmpc::qp uuvmpc::analysis
                     tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json fmt::fmt)

# The configuration and output layer includes toml++, nlohmann-json and fmt in every file.
target_precompile_headers(uuvmpc_io PRIVATE <toml++/toml.h> <nlohmann/json.hpp> <fmt/format.h> <Eigen/Dense>)

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uuvmpc/app/*.cpp)
add_executable(uuvmpc ${app_sources})
target_link_libraries(uuvmpc PRIVATE uuvmpc::io CLI11::CLI11 uuvmpc_warnings)
# The build tree mirrors an install prefix: build/<preset>/bin/uuvmpc finds its data files in
# ../share/uuvmpc (app/data_dir.cpp), where the root CMakeLists.txt links the source tree's.
set_target_properties(uuvmpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
