file(GLOB URBANVORO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(urbanvoro ${URBANVORO_CLI_SOURCES})
target_link_libraries(urbanvoro PRIVATE urbanvoro_core)
