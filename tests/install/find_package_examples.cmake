# ctest install.find_package_examples: what a user of the installed package sees.
#  1. cmake --install <build> --prefix <temp>/prefix, and a look at what was installed;
#  2. examples/ configured as an outside project (CMAKE_PREFIX_PATH=<temp>/prefix), built, and its
#     three programs run (each checks its own numbers and exits non-zero on a failure);
#  3. the installed command line finds its data beside itself (<prefix>/share/uuvmpc).
# <temp> is a fresh folder in the system's temporary directory, removed on success (kept, and
# named, on failure). Nothing is written to the source tree.
#
#   cmake -DBUILD_DIR=... -DEXAMPLES_DIR=... -DSOURCE_DIR=... -DGENERATOR=... [-DMAKE_PROGRAM=...]
#         [-DCXX_COMPILER=...] [-DCXX_COMPILER_LAUNCHER=...] [-DCXX_FLAGS=...] [-DBUILD_TYPE=...]
#         [-DCXX_FLAGS_CONFIG=<CMAKE_CXX_FLAGS_<BUILD_TYPE>>]
#         -P find_package_examples.cmake
cmake_minimum_required(VERSION 3.25)
foreach(var IN ITEMS BUILD_DIR EXAMPLES_DIR SOURCE_DIR GENERATOR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "find_package_examples.cmake: -D${var}=... is required")
  endif()
endforeach()

if(DEFINED ENV{TMPDIR} AND IS_DIRECTORY "$ENV{TMPDIR}")
  set(tmp "$ENV{TMPDIR}")
else()
  set(tmp /tmp)
endif()
string(RANDOM LENGTH 8 ALPHABET 0123456789abcdefghijklmnopqrstuvwxyz suffix)
set(work "${tmp}/uuvmpc-install-test-${suffix}")
set(prefix "${work}/prefix")
file(REMOVE_RECURSE "${work}")
file(MAKE_DIRECTORY "${work}")

# Runs a command; on failure prints its output and stops (the temporary folder is kept).
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what}: FAILED (${rc})\n  command: ${ARGN}\n${out}\n(files kept in ${work})")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

function(fail message)
  message(FATAL_ERROR "${message}\n(files kept in ${work})")
endfunction()

# 1. Install.
run("install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
message(STATUS "installed into ${prefix}")
foreach(f IN ITEMS bin/uuvmpc include/uuvmpc/uuvmpc.hpp include/uuvmpc/model/types.hpp
                   include/uuvmpc/io/vehicle_file.hpp lib/cmake/uuvmpc/uuvmpcConfig.cmake
                   lib/cmake/uuvmpc/uuvmpcConfigVersion.cmake lib/cmake/uuvmpc/uuvmpcTargets.cmake
                   share/uuvmpc/vehicles/jiaolong.toml share/uuvmpc/scenarios/depth.toml)
  if(NOT EXISTS "${prefix}/${f}")
    fail("not installed: ${f}")
  endif()
endforeach()
file(GLOB_RECURSE installed RELATIVE "${prefix}" "${prefix}/*")
foreach(f IN LISTS installed)
  if(f MATCHES "^include/uuvmpc/app/|test_support|random_qp")
    fail("installed, but not part of the library: ${f}")
  endif()
endforeach()
# The package is relocatable: no installed CMake file names the source or the build tree.
file(GLOB cmake_files "${prefix}/lib/cmake/uuvmpc/*.cmake")
foreach(f IN LISTS cmake_files)
  file(READ "${f}" text)
  foreach(tree IN ITEMS "${SOURCE_DIR}" "${BUILD_DIR}")
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      fail("${f} names ${tree}")
    endif()
  endforeach()
endforeach()

# 2. The examples, as an outside project.
set(configure_args -S "${EXAMPLES_DIR}" -B "${work}/examples" -G "${GENERATOR}"
                   "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
foreach(pair IN ITEMS MAKE_PROGRAM:CMAKE_MAKE_PROGRAM CXX_COMPILER:CMAKE_CXX_COMPILER
                      CXX_COMPILER_LAUNCHER:CMAKE_CXX_COMPILER_LAUNCHER CXX_FLAGS:CMAKE_CXX_FLAGS
                      BUILD_TYPE:CMAKE_BUILD_TYPE)
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 from)
  list(GET pair 1 to)
  if(NOT "${${from}}" STREQUAL "")
    list(APPEND configure_args "-D${to}=${${from}}")
  endif()
endforeach()
if(NOT "${BUILD_TYPE}" STREQUAL "" AND NOT "${CXX_FLAGS_CONFIG}" STREQUAL "")
  string(TOUPPER "${BUILD_TYPE}" config)
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS_${config}=${CXX_FLAGS_CONFIG}")
endif()
run("configure examples/" ${CMAKE_COMMAND} ${configure_args})
file(STRINGS "${work}/examples/CMakeCache.txt" found REGEX "^uuvmpc_DIR:")
if(NOT found STREQUAL "uuvmpc_DIR:PATH=${prefix}/lib/cmake/uuvmpc")
  fail("examples/ found uuvmpc elsewhere than the temporary prefix: ${found}")
endif()
run("build examples/" ${CMAKE_COMMAND} --build "${work}/examples")
message(STATUS "examples/ built against ${prefix}")

set(data "${prefix}/share/uuvmpc")
foreach(program IN ITEMS closed_loop_mpc custom_controller load_files
                         "load_files|${data}/vehicles/bluerov2-heavy.toml|${data}/scenarios/bluerov2-hover.toml")
  string(REPLACE "|" ";" command "${program}")
  list(GET command 0 name)
  list(POP_FRONT command)
  run("examples/${name}" "${work}/examples/${name}" ${command})
  list(JOIN command " " arguments)
  message(STATUS "examples/${name} ${arguments}: ok\n${run_output}")
endforeach()

# 3. The installed command line, with no UUVMPC_DATA_DIR, reads the installed scenarios.
run("installed uuvmpc paper" ${CMAKE_COMMAND} -E env --unset=UUVMPC_DATA_DIR
    "${prefix}/bin/uuvmpc" paper --no-plots --out "${work}/paper")
if(NOT EXISTS "${work}/paper/tables.md")
  fail("installed uuvmpc paper wrote no tables.md")
endif()
message(STATUS "installed bin/uuvmpc paper: ok (data from ${data})")

file(REMOVE_RECURSE "${work}")
