# libFuzzer targets (issue 2): every tests/fuzz/fuzz_*.cpp is built with
# clang (-fsanitize=fuzzer,address,undefined) in its own CMake project, since
# the main build uses g++. Each gets a short ctest run (label `fuzz`) over the
# committed seed corpus tests/fuzz/corpus/<name without fuzz_>/ that fails on
# any finding (a crash, a sanitizer report, an exception other than the
# documented errors, a hang).
if(NOT URBANVORO_BUILD_FUZZ)
  return()
endif()

find_program(URBANVORO_CLANGXX NAMES clang++ clang++-14)
if(NOT URBANVORO_CLANGXX)
  message(WARNING "URBANVORO_BUILD_FUZZ: clang++ not found; fuzz targets are skipped "
                  "(install clang and libclang-rt-14-dev, see scripts/install_deps.sh)")
  return()
endif()

set(URBANVORO_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzzer runs in ctest")
set(URBANVORO_FUZZ_JOBS 2 CACHE STRING "Parallel compile jobs of the fuzz sub-build")

include(ExternalProject)
set(fuzz_bin ${CMAKE_BINARY_DIR}/fuzz)
ExternalProject_Add(urbanvoro_fuzzers
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/project
  BINARY_DIR ${fuzz_bin}
  CMAKE_ARGS
    -DCMAKE_CXX_COMPILER=${URBANVORO_CLANGXX}
    -DCMAKE_BUILD_TYPE=RelWithDebInfo
    -DURBANVORO_ROOT=${CMAKE_SOURCE_DIR}
  BUILD_COMMAND ${CMAKE_COMMAND} --build ${fuzz_bin} -j ${URBANVORO_FUZZ_JOBS}
  BUILD_ALWAYS ON
  INSTALL_COMMAND "")

file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" format ${name})
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND}
      -DFUZZER=${fuzz_bin}/${name}
      -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${format}
      -DDICT=${CMAKE_CURRENT_SOURCE_DIR}/${format}.dict
      -DWORK=${CMAKE_BINARY_DIR}/fuzz-work/${format}
      -DSECONDS=${URBANVORO_FUZZ_SECONDS}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
