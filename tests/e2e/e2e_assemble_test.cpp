// End-to-end acceptance of issue 5 inside `mesh`: raw City4CFD output (a
// building whose bottom duplicates the terrain triangles beneath it) is
// assembled automatically, announced in the log and in report.json, and
// meshed into a mesh checkMesh accepts with the input's patch names; the
// case file's "assembly": {"mode": "off"} turns it off. The Delft LoD1.2
// case (tests/e2e/delft_lod12_case.json) is the real-data variant.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../unit/domain_shapes.h"
#include "core/assemble/assemble.h"
#include "core/export/polymesh_writer.h"
#include "e2e_util.h"
#include "e2e_volume.h"

namespace fs = std::filesystem;
using namespace urbanvoro;

namespace {

// City4CFD's raw Delft LoD1.2 output (../shared/data, SOURCES.md).
fs::path delft_lod12() {
  return fs::path(URBANVORO_DATA_DIR) / "real/delft_city4cfd/Delft_lod12.obj";
}

// tests/e2e/delft_lod12_case.json with the absolute path of the input.
void write_delft_case(const fs::path& path) {
  nlohmann::json c = nlohmann::json::parse(
      e2e::slurp(fs::path(URBANVORO_SOURCE_DIR) / "tests/e2e/delft_lod12_case.json"));
  c["input"] = delft_lod12().string();
  std::ofstream(path) << c.dump(2);
}

/// City4CFD-like raw domain: box [0,4]² × [0,3] (Terrain, Sides, Top) and a
/// building [1,2]² × [0,1] written with its bottom, which duplicates two
/// terrain triangles. Fluid volume once assembled: 48 − 1.
fs::path write_raw_domain(const fs::path& dir) {
  TriangleSoup s;
  test::add_box(s, {0, 0, 0}, {4, 4, 3}, "Box", /*inward=*/true, 4);
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    Vec3 c{};
    for (auto v : s.triangles[t]) c += s.points[v] / 3.0;
    s.triangle_patch[t] = s.patch_index(c.z == 0 ? "Terrain" : c.z == 3 ? "Top" : "Sides");
  }
  test::add_box(s, {1, 1, 0}, {2, 2, 1}, "Buildings");
  const fs::path p = dir / "raw.obj";
  write_domain_obj(s, p.string());
  return p;
}

/// checkMesh's verdict: every check passes ("Mesh OK"), skewness included
/// since the Voronoi stage's skewness repair.
void expect_check_mesh_passes(const fs::path& out, const fs::path& scratch) {
  const auto check = e2e::check_mesh(out, scratch);
  ASSERT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("Mesh OK"), std::string::npos) << check.out;
}

std::set<std::string> written_patches(const fs::path& out) {
  std::set<std::string> names;
  for (const auto& p : read_polymesh(out).patches) names.insert(p.name);
  return names;
}

}  // namespace

TEST(E2eAssemble, RawCity4cfdOutputIsAssembledInsideMesh) {
  const fs::path scratch = e2e::fresh_dir("assemble_raw");
  const fs::path raw = write_raw_domain(scratch);
  const fs::path out = scratch / "case";
  const auto r = e2e::mesh(raw, out, scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  // Announced in the log ...
  EXPECT_NE(r.out.find("assembling the input first (raw City4CFD output: 4 faces coincide"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("assembly: removed 2 coincident face pairs"), std::string::npos) << r.out;
  // ... and in the report, with what changed and the volumes.
  const auto report = nlohmann::json::parse(e2e::slurp(out / "report.json"));
  const auto& a = report["assembly"];
  EXPECT_TRUE(a["ran"].get<bool>()) << a.dump(1);
  EXPECT_EQ(a["mode"], "auto");
  EXPECT_EQ(a["coincident_faces"].get<int>(), 4);
  EXPECT_EQ(a["coincident_pairs_removed"].get<int>(), 2);
  EXPECT_TRUE(a["volume_before"].is_null());  // the raw input encloses no volume
  EXPECT_NEAR(a["volume_after"].get<double>(), 47, 1e-9);
  EXPECT_EQ(a["triangles_in"].get<int>(), 192 + 12);
  EXPECT_EQ(a["triangles_out"].get<int>(), 192 + 12 - 4);
  EXPECT_NEAR(report["input"]["enclosed_volume"].get<double>(), 47, 1e-9);
  EXPECT_TRUE(report["timings_s"].contains("assemble"));
  expect_check_mesh_passes(out, scratch);
  EXPECT_EQ(written_patches(out), (std::set<std::string>{"Terrain", "Sides", "Top", "Buildings"}));
  fs::remove_all(scratch);
}

TEST(E2eAssemble, CaseFileSwitchTurnsAssemblyOff) {
  const fs::path scratch = e2e::fresh_dir("assemble_off");
  write_raw_domain(scratch);
  {
    std::ofstream f(scratch / "case.json");
    f << R"({"input": "raw.obj", "assembly": {"mode": "off"}})";
  }
  const fs::path out = scratch / "case";
  const auto r = e2e::mesh(scratch / "case.json", out, scratch);
  EXPECT_EQ(r.exit_code, 3) << r.err << r.out;
  EXPECT_NE(r.err.find("coincident_faces"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("assembling"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(scratch);
}

TEST(E2eAssemble, ValidInputIsNotAssembled) {
  const fs::path scratch = e2e::fresh_dir("assemble_valid");
  const fs::path out = scratch / "case";
  const auto r = e2e::run(e2e::urbanvoro() + " mesh " +
                              e2e::quote(fs::path(URBANVORO_DATA_DIR) / "plc/cube.off") + " -o " +
                              e2e::quote(out) + " --stop-after refine",
                          scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto report = nlohmann::json::parse(e2e::slurp(out / "report.json"));
  EXPECT_FALSE(report["assembly"]["ran"].get<bool>());
  EXPECT_EQ(report["assembly"]["coincident_faces"].get<int>(), 0);
  EXPECT_NE(report["assembly"]["reason"].get<std::string>().find("no coincident faces"),
            std::string::npos);
  fs::remove_all(scratch);
}

// ... and stays converged with the sizing halved (issue 3's acceptance): the
// domain assembled by `urbanvoro assemble`, then `mesh` with half the
// automatic max_triangle_area (82.314 for Delft's bounding box, see
// Refiner::automatic_max_triangle_area). Measured 2026-12-14: 31
// iterations, 460 768 triangles, 286 s at low priority beside tests.
TEST(E2eAssemble, DelftLoD12RefinementConvergesWithHalvedSizing) {
  const fs::path scratch = e2e::fresh_dir("assemble_delft_halved");
  const fs::path input = delft_lod12();
  ASSERT_TRUE(fs::exists(input)) << input;
  const fs::path domain = scratch / "d.obj";
  const auto a = e2e::run(
      e2e::urbanvoro() + " assemble " + e2e::quote(input) + " -o " + e2e::quote(domain), scratch);
  ASSERT_EQ(a.exit_code, 0) << a.err << a.out;
  const nlohmann::json c = {{"input", domain.string()},
                            {"threads", 2},
                            {"patch_defaults", {{"max_triangle_area", 0.5 * 82.31404746647156}}}};
  {
    std::ofstream f(scratch / "case.json");
    f << c.dump(2);
  }
  const fs::path out = scratch / "case";
  const auto r = e2e::mesh(scratch / "case.json", out, scratch, "--stop-after refine --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto report = nlohmann::json::parse(e2e::slurp(out / "report.json"));
  const auto& refinement = report["refinement"];
  EXPECT_TRUE(refinement["converged"].get<bool>()) << refinement["non_converging_regions"].dump(1);
  EXPECT_EQ(refinement["uncovered_triangles"].get<int>(), 0);
  fs::remove_all(scratch);
}

// Issue 5's acceptance on real data, and issue 3's on the assembled Delft
// domain: `urbanvoro mesh` on City4CFD's raw Delft_lod12.obj with the
// default sizing (tests/e2e/delft_lod12_case.json) assembles it, refines it
// to convergence (zero uncovered triangles) and writes a mesh that
// checkMesh passes, with the input's nine patches, whose cells fill exactly
// what the refined surface encloses. Measured 2026-12-14 on the 2-core
// machine: 33 iterations, 456 908 triangles, 830 242 cells, 4.5 min, 2.3 GB.
TEST(E2eAssemble, DelftLoD12MeshPassesCheckMesh) {
  const fs::path scratch = e2e::fresh_dir("assemble_delft");
  ASSERT_TRUE(fs::exists(delft_lod12())) << delft_lod12();
  write_delft_case(scratch / "case.json");
  const fs::path out = scratch / "case";
  const auto r = e2e::mesh(scratch / "case.json", out, scratch, "--quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto report = nlohmann::json::parse(e2e::slurp(out / "report.json"));
  EXPECT_TRUE(report["assembly"]["ran"].get<bool>());
  const auto& refinement = report["refinement"];
  EXPECT_TRUE(refinement["converged"].get<bool>()) << refinement["non_converging_regions"].dump(1);
  EXPECT_EQ(refinement["uncovered_triangles"].get<int>(), 0);
  EXPECT_GT(refinement["surface_triangles"].get<int>(), 59000);
  const std::set<std::string> patches{"Terrain", "Buildings", "Side_0",     "Side_1", "Side_2",
                                      "Side_3",  "Top",       "Vegetation", "Water"};
  // The refined surface keeps every patch of the input ...
  std::set<std::string> groups;
  std::ifstream obj(out / "refined_surface.obj");
  for (std::string line; std::getline(obj, line);)
    if (line.rfind("g ", 0) == 0) groups.insert(line.substr(2));
  EXPECT_EQ(groups, patches);
  // ... and so does the mesh, which OpenFOAM accepts.
  expect_check_mesh_passes(out, scratch);
  const PolyMesh mesh = read_polymesh(out);
  std::set<std::string> written;
  for (const auto& p : mesh.patches) written.insert(p.name);
  EXPECT_EQ(written, patches);
  // The cells fill exactly what the refined surface encloses (as in
  // e2e_mesh_test); against the assembled domain the refinement's edge
  // flips on the non-flat terrain leave a small deviation (2.1e-5 measured).
  const auto volumes = polymesh_cell_volumes(mesh);
  double mesh_volume = 0;
  for (std::size_t i = 0; i < volumes.size(); ++i) {
    ASSERT_GT(volumes[i], 0) << "cell " << i << " is inverted";
    mesh_volume += volumes[i];
  }
  const double refined_volume = e2e::refined_surface_volume(out);
  EXPECT_NEAR(mesh_volume / refined_volume, 1.0, 1e-9);
  const double domain_volume = report["assembly"]["volume_after"].get<double>();
  EXPECT_NEAR(mesh_volume / domain_volume, 1.0, 1e-4);
  std::printf("[ Delft LoD1.2 ] cells %zu, volume deviation from the assembled domain %.3g\n",
              mesh.cell_count, std::abs(mesh_volume - domain_volume) / domain_volume);
  fs::remove_all(scratch);
}

// The same input gives the same domain whatever its path is spelled as:
// CGAL's corefinement breaks ties by memory address, and before assembly
// ran on a heap of its own (core/util/deterministic_heap.h) the length of
// the path (which malloc's layout follows) gave three different Delft
// LoD1.2 domains for three spellings, so a mesh made here could differ from
// one made in another folder, and this test's scratch folder (named by the
// process id) could change the result from run to run.
TEST(E2eAssemble, DelftLoD12DomainDoesNotDependOnTheInputPath) {
  const fs::path scratch = e2e::fresh_dir("assemble_path");
  const fs::path input = delft_lod12();
  ASSERT_TRUE(fs::exists(input)) << input;
  const fs::path deep = scratch / "a_folder_with_a_much_longer_name/and_one_more_level";
  fs::create_directories(deep);
  fs::create_symlink(fs::absolute(input), scratch / "d.obj");
  fs::create_symlink(fs::absolute(input), deep / "Delft_lod12_raw_city4cfd_output.obj");
  std::string domains[2];
  const fs::path inputs[2] = {scratch / "d.obj", deep / "Delft_lod12_raw_city4cfd_output.obj"};
  for (int i = 0; i < 2; ++i) {
    const fs::path out = scratch / ("domain" + std::to_string(i) + ".obj");
    const auto a =
        e2e::run(e2e::urbanvoro() + " assemble " + e2e::quote(inputs[i]) + " -o " + e2e::quote(out),
                 scratch);
    ASSERT_EQ(a.exit_code, 0) << a.err << a.out;
    domains[i] = e2e::slurp(out);
  }
  EXPECT_GT(domains[0].size(), 1000000u);
  EXPECT_TRUE(domains[0] == domains[1]) << "the two spellings gave different domains";
  fs::remove_all(scratch);
}

// Issue 5's acceptance for LoD2.2: `urbanvoro assemble Delft_lod22.obj`
// writes a domain that `urbanvoro check` accepts, one fluid region with all
// nine patches of the input, every building kept (the 1 mm offset of
// touching buildings and the repairs are reported; tests/unit/
// assemble_boolean_test.cpp has one small case per failure kind).
TEST(E2eAssemble, DelftLoD22AssemblesIntoADomainCheckAccepts) {
  const fs::path scratch = e2e::fresh_dir("assemble_delft_lod22");
  const fs::path input = fs::path(URBANVORO_DATA_DIR) / "real/delft_city4cfd/Delft_lod22.obj";
  ASSERT_TRUE(fs::exists(input)) << input;
  const fs::path domain = scratch / "domain.obj", report = scratch / "report.json";
  const auto a = e2e::run(e2e::urbanvoro() + " assemble " + e2e::quote(input) + " -o " +
                              e2e::quote(domain) + " --report " + e2e::quote(report),
                          scratch);
  ASSERT_EQ(a.exit_code, 0) << a.err << a.out;
  EXPECT_NE(a.out.find("result: valid domain"), std::string::npos) << a.out;
  const auto rep = nlohmann::json::parse(e2e::slurp(report));
  EXPECT_TRUE(rep["valid"].get<bool>());
  EXPECT_EQ(rep["buildings_in"].get<int>(), 150);
  EXPECT_EQ(rep["buildings_skipped"].get<int>(), 0);
  EXPECT_EQ(rep["building_solids_united"].get<int>(), 150);
  EXPECT_GT(rep["touch_offset"]["buildings"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(rep["touch_offset"]["distance"].get<double>(), 1e-3);

  const auto c = e2e::run(e2e::urbanvoro() + " check " + e2e::quote(domain) + " --json", scratch);
  ASSERT_EQ(c.exit_code, 0) << c.err << c.out.substr(0, 4000);
  const auto check = nlohmann::json::parse(c.out);
  EXPECT_TRUE(check["valid"].get<bool>());
  EXPECT_EQ(check["errors"].get<int>(), 0);
  EXPECT_EQ(check["shell_count"].get<int>(), 1);
  std::set<std::string> names;
  for (const auto& p : check["patches"])
    if (p["faces"].get<int>() > 0) names.insert(p["name"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"Terrain", "Buildings", "Side_0", "Side_1", "Side_2",
                                          "Side_3", "Top", "Vegetation", "Water"}));
  EXPECT_NEAR(check["enclosed_volume"].get<double>(), rep["volume_after"].get<double>(),
              1e-6 * rep["volume_after"].get<double>());
  fs::remove_all(scratch);
}
