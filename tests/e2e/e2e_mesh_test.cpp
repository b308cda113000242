// End-to-end acceptance of issue 4: `urbanvoro mesh` on every test surface
// and sample gives a mesh OpenFOAM's checkMesh accepts, with the input's
// patch names, filling exactly the volume its boundary encloses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>

#include "core/config/case_file.h"
#include "core/domain/domain.h"
#include "core/export/polymesh_writer.h"
#include "core/export/surface_writers.h"
#include "core/io/read.h"
#include "core/pipeline/pipeline.h"
#include "e2e_util.h"
#include "e2e_volume.h"

namespace fs = std::filesystem;
using namespace urbanvoro;

namespace {

struct MeshCase {
  std::string name;
  std::string input;  // relative to the source tree (assets/...) or the data dir (plc/...)
  bool planar;        // piecewise-planar City4CFD-style domain: volume equals the input's
};

fs::path resolve(const std::string& input) {
  if (input.rfind("assets/", 0) == 0) return fs::path(URBANVORO_SOURCE_DIR) / input;
  return fs::path(URBANVORO_DATA_DIR) / input;
}

class E2eMesh : public ::testing::TestWithParam<MeshCase> {};

TEST_P(E2eMesh, MeshPassesCheckMeshAndFillsTheSurface) {
  const MeshCase& c = GetParam();
  const fs::path input = resolve(c.input);
  ASSERT_TRUE(fs::exists(input)) << input;
  const fs::path scratch = e2e::fresh_dir(c.name);
  const fs::path out = scratch / "case";

  const auto r = e2e::mesh(input, out, scratch, "--vtk --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_TRUE(r.out.empty()) << "--quiet printed: " << r.out;

  const auto report = nlohmann::json::parse(e2e::slurp(out / "report.json"));
  EXPECT_TRUE(report["refinement"]["converged"].get<bool>()) << report["refinement"].dump(1);
  for (const char* key : {"input", "refinement", "seeds", "mesh", "quality", "conformity",
                          "timings_s", "peak_memory_mb", "config"})
    EXPECT_TRUE(report.contains(key)) << key;

  // OpenFOAM's own verdict: every check passes, skewness included (issue 4).
  const auto check = e2e::check_mesh(out, scratch);
  ASSERT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("Mesh OK"), std::string::npos) << check.out << check.err;
  // The report's quality figures are checkMesh's (same definitions).
  auto figure_after = [&](const std::string& label) {
    const auto at = check.out.find(label);
    return at == std::string::npos ? -1.0 : std::atof(check.out.c_str() + at + label.size());
  };
  const double foam_skewness = figure_after("Max skewness = ");
  const double foam_non_orthogonality = figure_after("Mesh non-orthogonality Max: ");
  ASSERT_GT(foam_skewness, 0) << check.out;
  ASSERT_GT(foam_non_orthogonality, 0) << check.out;
  EXPECT_NEAR(report["quality"]["max_skewness"].get<double>(), foam_skewness, 1e-4 * foam_skewness);
  EXPECT_NEAR(report["quality"]["max_non_orthogonality_deg"].get<double>(), foam_non_orthogonality,
              1e-4 * foam_non_orthogonality);
  // The skewness repair's history: one entry per build, the last one the
  // mesh that was written (internal faces only, so at most the maximum).
  const auto& history = report["mesh"]["skewness_repair_history"];
  ASSERT_TRUE(history.is_array()) << report["mesh"].dump(1);
  EXPECT_EQ(history.size(),
            report["mesh"]["voronoi"]["skewness_repair_rounds"].get<std::size_t>() + 1);
  EXPECT_LE(history.back()["max_skewness"].get<double>(),
            report["quality"]["max_skewness"].get<double>() * (1 + 1e-12));
  EXPECT_EQ(history.back()["faces_above_target"].get<double>(),
            report["mesh"]["voronoi"]["faces_above_repair_target_after"].get<double>());
  // No near-zero-area face (issue 4; core/voronoi/short_edges.h): none below
  // 1e-12 of the local cell size squared.
  EXPECT_EQ(report["quality"]["tiny_faces"].get<std::size_t>(), 0u);
  EXPECT_GE(report["quality"]["min_face_area_relative"].get<double>(), 1e-12);

  // Patch names: the input's groups (renamed where the case file says so).
  CaseConfig config;
  if (input.extension() == ".json")
    config = load_case_file(input);
  else
    config.inputs = {input};
  const TriangleSoup soup = load_stage(config);
  std::set<std::string> expected;
  for (const auto& name : soup.patch_names) expected.insert(boundary_naming(config, name).name);
  const PolyMesh mesh = read_polymesh(out);
  std::set<std::string> written;
  for (const auto& p : mesh.patches) written.insert(p.name);
  EXPECT_EQ(written, expected);
  EXPECT_EQ(report["mesh"]["cells"].get<std::size_t>(), mesh.cell_count);

  // The cells fill exactly what the refined surface encloses.
  const auto volumes = polymesh_cell_volumes(mesh);
  for (std::size_t i = 0; i < volumes.size(); ++i)
    ASSERT_GT(volumes[i], 0) << "cell " << i << " is inverted";
  const double mesh_volume = std::accumulate(volumes.begin(), volumes.end(), 0.0);
  const double refined_volume = e2e::refined_surface_volume(out);
  EXPECT_NEAR(mesh_volume / refined_volume, 1.0, 1e-9)
      << "mesh " << mesh_volume << " refined surface " << refined_volume;

  ValidationResult domain = validate(soup);
  ASSERT_TRUE(domain.valid());
  const double input_volume = domain.domain.enclosed_volume;
  const double deviation = std::abs(mesh_volume - input_volume) / input_volume;
  RecordProperty("input_volume_relative_deviation", std::to_string(deviation));
  if (c.planar) {
    EXPECT_LT(deviation, 1e-6) << "mesh " << mesh_volume << " input " << input_volume;
  }
  std::printf(
      "[ %s ] cells %zu, input volume deviation %.3g, max non-orthogonality %.2f deg, max "
      "skewness %.3f (checkMesh)\n",
      c.name.c_str(), mesh.cell_count, deviation, foam_non_orthogonality, foam_skewness);
  fs::remove_all(scratch);
}

std::string case_name(const ::testing::TestParamInfo<MeshCase>& info) {
  return info.param.name;
}

INSTANTIATE_TEST_SUITE_P(
    Surfaces, E2eMesh,
    ::testing::Values(
        MeshCase{"plc_cube", "plc/cube.off", true},
        MeshCase{"plc_cube_meshed", "plc/cube-meshed.off", true},
        MeshCase{"plc_cross", "plc/cross.off", true}, MeshCase{"plc_u", "plc/u.off", false},
        MeshCase{"plc_oblong", "plc/oblong.off", false},
        MeshCase{"plc_part", "plc/part.off", false}, MeshCase{"plc_joint", "plc/joint.off", false},
        MeshCase{"plc_sphere966", "plc/sphere966.off", false},
        MeshCase{"plc_fandisk", "plc/fandisk.off", false},
        MeshCase{"city4cfd_single_building", "city4cfd/single_building.obj", true},
        MeshCase{"city4cfd_box_building_water", "city4cfd/box_building_water.obj", true},
        MeshCase{"city4cfd_block_3x3_water", "city4cfd/block_3x3_water.obj", true},
        MeshCase{"sample_single_block", "assets/samples/single_block/case.json", true},
        MeshCase{"sample_two_buildings", "assets/samples/two_buildings/case.json", true}),
    case_name);

// Interior sites graded to the surface cells (interior.grade_to_surface_cells)
// on single_building: before the short-edge pass one face of 1.4e-15 m²
// between two surface cells, left by nearly cospherical seeds, had a
// non-orthogonality of 78.9 degrees (checkMesh: 1 face above 70). The pass
// collapses the 1e-10-of-the-cell-size edges such faces are made of.
TEST(E2eMeshShortEdges, GradedSingleBuildingHasNoNearZeroFaces) {
  const fs::path input = resolve("city4cfd/single_building.obj");
  ASSERT_TRUE(fs::exists(input)) << input;
  const fs::path scratch = e2e::fresh_dir("graded_single_building");
  const fs::path out = scratch / "case";
  const nlohmann::json config = {{"input", input.string()},
                                 {"interior", {{"grade_to_surface_cells", true}}}};
  std::ofstream(scratch / "case.json") << config.dump(1);
  const auto r = e2e::mesh(scratch / "case.json", out, scratch, "--quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto report = nlohmann::json::parse(e2e::slurp(out / "report.json"));
  EXPECT_GT(report["mesh"]["voronoi"]["interior_grading_builds"].get<double>(), 0);
  EXPECT_GT(report["mesh"]["short_edges_collapsed"].get<std::size_t>(), 0u);
  EXPECT_EQ(report["mesh"]["voronoi"]["short_edges_kept"].get<double>(), 0);
  EXPECT_EQ(report["quality"]["tiny_faces"].get<std::size_t>(), 0u);
  EXPECT_GE(report["quality"]["min_face_area_relative"].get<double>(), 1e-12);
  EXPECT_GE(report["quality"]["min_edge_length_relative"].get<double>(), 1e-6);

  const auto check = e2e::check_mesh(out, scratch);
  ASSERT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("Mesh OK"), std::string::npos) << check.out;
  const auto at = check.out.find("Mesh non-orthogonality Max: ");
  ASSERT_NE(at, std::string::npos) << check.out;
  const double non_orthogonality =
      std::atof(check.out.c_str() + at + std::string("Mesh non-orthogonality Max: ").size());
  EXPECT_GT(non_orthogonality, 0);
  EXPECT_LT(non_orthogonality, 70.0) << check.out;

  // The cells fill exactly what the refined surface encloses.
  const PolyMesh mesh = read_polymesh(out);
  const auto volumes = polymesh_cell_volumes(mesh);
  const double mesh_volume = std::accumulate(volumes.begin(), volumes.end(), 0.0);
  EXPECT_NEAR(mesh_volume / e2e::refined_surface_volume(out), 1.0, 1e-9);
  std::printf(
      "[ graded single_building ] short edges collapsed %zu, faces removed %zu, max "
      "non-orthogonality %.2f deg (checkMesh)\n",
      report["mesh"]["short_edges_collapsed"].get<std::size_t>(),
      report["mesh"]["faces_removed"].get<std::size_t>(), non_orthogonality);
  fs::remove_all(scratch);
}

}  // namespace
