cmake_minimum_required(VERSION 3.20)
project(UrbanVoro VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(URBANVORO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(URBANVORO_BUILD_GUI "Build urbanvoro_render and urbanvoro-gui" ON)
option(URBANVORO_BUILD_TESTS "Build the test suite" ON)
option(URBANVORO_BUILD_BENCH "Build the benchmarks in tests/bench" OFF)
option(URBANVORO_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra)
if(URBANVORO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# CGAL is header-only here; its headers are slow to compile, so only the few
# translation units that need it include it (see core/CMakeLists.txt).
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(app/cli)
if(URBANVORO_BUILD_GUI AND EXISTS ${CMAKE_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
  add_subdirectory(app/gui)
endif()
if(URBANVORO_BUILD_TESTS OR URBANVORO_BUILD_BENCH OR URBANVORO_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
