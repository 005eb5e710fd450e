# Support code shared by the tests and the benchmarks, one library per layer it needs, so that a
# layer's test program links that layer and what is below it only (tests/CMakeLists.txt). Not
# part of the installed library. Headers are included as "support/<name>.hpp"; header-only ones
# (cli, temp_files, test_names: no layer; qp_solvers: qp; open_water: sim; scenario_error,
# synthetic_run: io) need no library.
#   uuvmpc_test_common    no layer: a CSV reader of the tests' own (trajectory.csv by column), the
#                         source tree's paths
#   uuvmpc_test_support   qp: random QPs with a known solution (the benchmarks use it too)
#   uuvmpc_test_vehicles  model: the shipped vehicles built in code
add_library(uuvmpc_test_common STATIC csv_columns.cpp test_paths.cpp)
target_compile_definitions(uuvmpc_test_common PRIVATE UUVMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(uuvmpc_test_common PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(uuvmpc_test_common PRIVATE uuvmpc_warnings)

add_library(uuvmpc_test_support STATIC random_qp.cpp)
target_link_libraries(uuvmpc_test_support PUBLIC uuvmpc::qp uuvmpc_test_common PRIVATE uuvmpc_warnings)

add_library(uuvmpc_test_vehicles STATIC vehicles.cpp)
target_link_libraries(uuvmpc_test_vehicles PUBLIC uuvmpc::model uuvmpc_test_common PRIVATE uuvmpc_warnings)
