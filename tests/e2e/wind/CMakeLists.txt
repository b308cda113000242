# Wind case end to end (issue 8): simpleFoam on a written wind case, with
# checkMesh, polyDualMesh, decomposePar and foamToVTK. Needs OpenFOAM (Debian
# package openfoam, v1912); without it the test is not registered, and
# configure says so.
if(NOT URBANVORO_BUILD_TESTS)
  return()
endif()
find_program(URBANVORO_SIMPLEFOAM simpleFoam)
if(NOT URBANVORO_SIMPLEFOAM)
  message(STATUS "simpleFoam not found: wind e2e tests (tests/e2e/wind) not built")
  return()
endif()
get_filename_component(URBANVORO_FOAM_BIN_DIR ${URBANVORO_SIMPLEFOAM} DIRECTORY)
foreach(tool checkMesh polyDualMesh decomposePar foamToVTK)
  if(NOT EXISTS ${URBANVORO_FOAM_BIN_DIR}/${tool})
    message(STATUS "${tool} not beside simpleFoam: wind e2e tests (tests/e2e/wind) not built")
    return()
  endif()
endforeach()
add_executable(wind_simplefoam_test wind_simplefoam_test.cpp)
target_link_libraries(wind_simplefoam_test PRIVATE urbanvoro_core GTest::gtest_main)
target_compile_definitions(wind_simplefoam_test PRIVATE
  URBANVORO_FOAM_BIN_DIR="${URBANVORO_FOAM_BIN_DIR}"
  URBANVORO_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  URBANVORO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(wind_simplefoam_test urbanvoro)
set_target_properties(wind_simplefoam_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(wind_simplefoam_test DISCOVERY_TIMEOUT 120 PROPERTIES LABELS e2e TIMEOUT 120)
