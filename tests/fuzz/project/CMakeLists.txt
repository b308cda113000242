# Separate CMake project for the libFuzzer targets (configured by
# tests/fuzz/CMakeLists.txt with clang++). The parsers under test are
# compiled here from source with coverage instrumentation and sanitizers:
# core/io, core/util and core/config (the case-file parser) only, none of
# which may need CGAL.
cmake_minimum_required(VERSION 3.20)
project(UrbanVoroFuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT URBANVORO_ROOT)
  message(FATAL_ERROR "configure with -DURBANVORO_ROOT=<source tree>")
endif()

file(GLOB lib_sources CONFIGURE_DEPENDS
  ${URBANVORO_ROOT}/core/io/*.cpp ${URBANVORO_ROOT}/core/util/*.cpp
  ${URBANVORO_ROOT}/core/config/*.cpp)
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${URBANVORO_ROOT}/tests/fuzz/fuzz_*.cpp)

find_package(ZLIB REQUIRED)
find_package(nlohmann_json QUIET)
find_package(Threads REQUIRED)

set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined)
add_library(fuzz_core STATIC ${lib_sources})
target_include_directories(fuzz_core PUBLIC ${URBANVORO_ROOT})
target_compile_options(fuzz_core PUBLIC -g -fno-omit-frame-pointer ${sanitizers}
                                 PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(fuzz_core PUBLIC ZLIB::ZLIB Threads::Threads)
if(nlohmann_json_FOUND)
  target_link_libraries(fuzz_core PUBLIC nlohmann_json::nlohmann_json)
endif()

foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${sanitizers})
  target_link_libraries(${name} PRIVATE fuzz_core)
endforeach()
