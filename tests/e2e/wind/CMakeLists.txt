# Wind case end to end (issue 8): simpleFoam on a written wind case. Needs
# OpenFOAM (Debian package openfoam, v1912); without it the test is not
# registered, and configure says so.
find_program(URBANVORO_SIMPLEFOAM simpleFoam)
find_program(URBANVORO_CHECKMESH checkMesh)
find_program(URBANVORO_DECOMPOSEPAR decomposePar)
if(NOT URBANVORO_SIMPLEFOAM OR NOT URBANVORO_CHECKMESH OR NOT URBANVORO_DECOMPOSEPAR)
  message(STATUS "simpleFoam, checkMesh or decomposePar not found: wind e2e tests (tests/e2e/wind) not built")
  return()
endif()
add_executable(wind_simplefoam_test wind_simplefoam_test.cpp)
target_link_libraries(wind_simplefoam_test PRIVATE urbanvoro_core GTest::gtest_main)
target_compile_definitions(wind_simplefoam_test PRIVATE URBANVORO_SIMPLEFOAM="${URBANVORO_SIMPLEFOAM}"
  URBANVORO_CHECKMESH="${URBANVORO_CHECKMESH}"
  URBANVORO_DECOMPOSEPAR="${URBANVORO_DECOMPOSEPAR}")
set_target_properties(wind_simplefoam_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(wind_simplefoam_test DISCOVERY_TIMEOUT 120 PROPERTIES LABELS e2e TIMEOUT 120)
