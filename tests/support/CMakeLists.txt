# Support code shared by the tests and the benchmarks: random QPs with a known solution. Not part
# of the installed library. Headers are included as "support/<name>.hpp".
add_library(uuvmpc_test_support STATIC random_qp.cpp)
target_include_directories(uuvmpc_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(uuvmpc_test_support PUBLIC uuvmpc::qp PRIVATE uuvmpc_warnings)
