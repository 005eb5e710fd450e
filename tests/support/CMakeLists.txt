# Support code shared by the tests and the benchmarks: random QPs with a known solution, a CSV
# reader of the tests' own (trajectory.csv by column), the source tree's paths. Not part of the
# installed library. Headers are included as "support/<name>.hpp".
add_library(uuvmpc_test_support STATIC csv_columns.cpp random_qp.cpp test_paths.cpp)
target_compile_definitions(uuvmpc_test_support PRIVATE UUVMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(uuvmpc_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(uuvmpc_test_support PUBLIC uuvmpc::qp PRIVATE uuvmpc_warnings)
