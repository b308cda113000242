# End-to-end tests: run the built `urbanvoro` as a user would, then check the
# result with OpenFOAM's checkMesh (label e2e).
if(NOT URBANVORO_BUILD_TESTS)
  return()
endif()

foreach(name e2e_cli_test e2e_mesh_test e2e_assemble_test e2e_delft_crop_test)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE urbanvoro_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    URBANVORO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    URBANVORO_DATA_DIR="${URBANVORO_DATA_DIR}"
    URBANVORO_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_dependencies(${name} urbanvoro)
endforeach()

# urbanvoro-crop: a box cut out of an assembled domain (real Delft geometry
# at CI size for e2e_delft_crop_test; e2e_crop_domain.cpp).
add_executable(urbanvoro-crop e2e_crop_domain.cpp)
target_link_libraries(urbanvoro-crop PRIVATE urbanvoro_core CGAL::CGAL TBB::tbb)
set_target_properties(urbanvoro-crop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

gtest_discover_tests(e2e_cli_test DISCOVERY_TIMEOUT 120 PROPERTIES LABELS e2e TIMEOUT 120)

# One ctest test per meshed surface (see e2e_mesh_test.cpp for the list);
# each asserts checkMesh's "Mesh OK". Cases not listed here are built but not
# run by ctest; run them with build/tests/e2e_mesh_test --gtest_filter='*<name>'.
# Listed: every case that refines to convergence today (see the refinement
# tests), fandisk included since C1/C2 read co-smoothness locally in regions
# that wrap around a fading crease (refiner.cpp, local_c1()).
set(URBANVORO_E2E_MESH_CASES
  plc_cube plc_cube_meshed plc_cross plc_sphere966 plc_part plc_joint plc_oblong plc_u plc_fandisk
  city4cfd_single_building city4cfd_box_building_water city4cfd_block_3x3_water
  sample_single_block sample_two_buildings)
foreach(case ${URBANVORO_E2E_MESH_CASES})
  set(filter Surfaces/E2eMesh.MeshPassesCheckMeshAndFillsTheSurface/${case})
  add_test(NAME e2e_mesh.${case} COMMAND e2e_mesh_test --gtest_filter=${filter})
  set_tests_properties(e2e_mesh.${case} PROPERTIES LABELS e2e TIMEOUT 300)
endforeach()

# Issue 4: no near-zero faces, also with the interior graded to the surface
# cells (core/voronoi/short_edges.h).
add_test(NAME e2e_mesh.graded_single_building_short_edges COMMAND e2e_mesh_test
  --gtest_filter=E2eMeshShortEdges.GradedSingleBuildingHasNoNearZeroFaces)
set_tests_properties(e2e_mesh.graded_single_building_short_edges PROPERTIES LABELS e2e TIMEOUT 300)

# Issue 5: assembly inside `mesh` (e2e_assemble_test.cpp); checkMesh must
# print "Mesh OK" as for e2e_mesh above.
foreach(test RawCity4cfdOutputIsAssembledInsideMesh CaseFileSwitchTurnsAssemblyOff
        ValidInputIsNotAssembled DelftLoD22AssemblesIntoADomainCheckAccepts
        DelftLoD12DomainDoesNotDependOnTheInputPath)
  add_test(NAME e2e_assemble.${test} COMMAND e2e_assemble_test --gtest_filter=E2eAssemble.${test})
  set_tests_properties(e2e_assemble.${test} PROPERTIES LABELS e2e TIMEOUT 300)
endforeach()
# `mesh Delft_lod12.obj` with the default sizing through checkMesh (issue 5's
# acceptance; also issue 3's: refinement converges on the assembled domain).
# Measured 2026-12-14 on the idle 2-core machine: 830 242 cells, 272 s
# (assembly 20, refine 87, seeds 31, Voronoi 100, quality 32), 2.3 GB peak;
# 387 s in the clean-clone CI run beside the other tests.
add_test(NAME e2e_assemble.DelftLoD12MeshPassesCheckMesh COMMAND e2e_assemble_test
  --gtest_filter=E2eAssemble.DelftLoD12MeshPassesCheckMesh)
# The longest test: COST makes ctest start it first on a fresh checkout
# (no timing data yet), so the rest of the suite runs beside it.
set_tests_properties(e2e_assemble.DelftLoD12MeshPassesCheckMesh PROPERTIES
  LABELS e2e TIMEOUT 1500 COST 1000)
# ... and refinement stays converged with the sizing halved (issue 3).
add_test(NAME e2e_assemble.DelftLoD12RefinementConvergesWithHalvedSizing COMMAND e2e_assemble_test
  --gtest_filter=E2eAssemble.DelftLoD12RefinementConvergesWithHalvedSizing)
set_tests_properties(e2e_assemble.DelftLoD12RefinementConvergesWithHalvedSizing PROPERTIES
  LABELS e2e TIMEOUT 900)

# Real Delft geometry after refinement, at CI size (e2e_delft_crop_test.cpp):
# crops of the assembled LoD1.2 domain through mesh and checkMesh, and the
# corner-end skewness repair on the west crop. One process, so the assembly
# (~20 s) runs once; ~2 min on 2 cores.
add_dependencies(e2e_delft_crop_test urbanvoro-crop)
add_test(NAME e2e_delft_crop COMMAND e2e_delft_crop_test)
set_tests_properties(e2e_delft_crop PROPERTIES LABELS e2e TIMEOUT 600)

add_subdirectory(wind)
