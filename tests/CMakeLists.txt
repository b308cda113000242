find_package(GTest REQUIRED)
include(GoogleTest)

# ../shared/data lies beside the checkout (CI copies shared/ there too).
set(URBANVORO_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Test geometry (shared/data)")

# One executable per unit-test file, so a broken file does not block the rest.
if(URBANVORO_BUILD_TESTS)
  file(GLOB URBANVORO_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
  foreach(src ${URBANVORO_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE urbanvoro_core GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      URBANVORO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      URBANVORO_DATA_DIR="${URBANVORO_DATA_DIR}"
      URBANVORO_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES LABELS unit)
  endforeach()
endif()

foreach(sub e2e gui fuzz bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
