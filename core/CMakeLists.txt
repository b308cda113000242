# urbanvoro_core: the meshing library. No OpenGL, GLFW or ImGui here.
file(GLOB_RECURSE URBANVORO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(urbanvoro_core STATIC ${URBANVORO_CORE_SOURCES})
target_include_directories(urbanvoro_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(urbanvoro_core
  PUBLIC nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE CGAL::CGAL TBB::tbb TBB::tbbmalloc OpenMeshCore)
target_compile_definitions(urbanvoro_core PRIVATE CGAL_LINKED_WITH_TBB)
# .obj.gz / .stl.gz inputs (core/io/read.cpp).
find_package(ZLIB REQUIRED)
target_link_libraries(urbanvoro_core PRIVATE ZLIB::ZLIB)
