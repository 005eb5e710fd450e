# uuvmpc's examples: a project of its own that uses an installed uuvmpc as any program would.
#
#   cmake --install build/default --prefix /tmp/uuvmpc           # from the uuvmpc repository
#   cmake -S examples -B /tmp/uuvmpc-examples -G Ninja -DCMAKE_PREFIX_PATH=/tmp/uuvmpc
#   cmake --build /tmp/uuvmpc-examples
#   /tmp/uuvmpc-examples/closed_loop_mpc
#
# Each program prints a few numbers, checks them and exits non-zero if a check fails (the test
# install.find_package_examples of the uuvmpc build does exactly the above).
cmake_minimum_required(VERSION 3.25)
project(uuvmpc_examples LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(uuvmpc CONFIG REQUIRED)
message(STATUS "uuvmpc ${uuvmpc_VERSION} from ${uuvmpc_DIR}, data files in ${uuvmpc_DATA_DIR}")

foreach(example IN ITEMS closed_loop_mpc custom_controller load_files)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE uuvmpc::uuvmpc)
  # Default for the data files (vehicles/, scenarios/): the installed share/uuvmpc.
  target_compile_definitions(${example} PRIVATE UUVMPC_EXAMPLES_DATA_DIR="${uuvmpc_DATA_DIR}")
endforeach()
