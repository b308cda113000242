// report.json carries issue 4's keys under their names; boundary naming
// follows the case file, then City4CFD's conventions; progress output suits
// terminals and logs.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "core/pipeline/pipeline.h"
#include "core/pipeline/report.h"
#include "core/util/progress.h"
#include "export_test_meshes.h"

using namespace urbanvoro;
using nlohmann::json;

namespace {
std::set<std::string> keys(const json& j) {
  std::set<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}
}  // namespace

TEST(ExportReport, HasIssueFourKeysWithTheirNames) {
  CaseConfig config;
  config.inputs = {"city.obj"};
  const PolyMesh mesh = test::hex_block(2, 2, 2);
  ReportData d;
  d.config = &config;
  d.stopped_after = "mesh";
  d.input_files = {"city.obj"};
  d.input_triangles = 12;
  d.input_patches = {{"Terrain", 2}, {"Top", 10}};
  d.refinement.ran = true;
  d.refinement.converged = true;
  d.refinement.surface_triangles = 40;
  d.refinement.history = {{1, 12, 5, 0, 0.1}, {2, 40, 0, 0, 0.2}};
  d.seeds_surface = 80;
  d.seeds_interior = 3;
  d.mesh = &mesh;
  QualityReport q;
  q.max_non_orthogonality_deg = 12.5;
  q.mean_non_orthogonality_deg = 4.0;
  q.max_skewness = 0.3;
  q.min_cell_volume = 0.9;
  q.max_cell_volume = 1.1;
  q.max_neighbour_volume_ratio = 1.2;
  q.total_volume = 8;
  d.quality = q;
  ConformityReport c;
  c.volume_relative_error = 1e-12;
  c.hausdorff_relative = 1e-10;
  c.mesh_volume = c.surface_volume = 8;
  c.patch_area_relative_error = {{"Terrain", 1e-13}};
  d.conformity = c;
  d.timings = {{"load", 0.1},    {"refine", 1},   {"seeds", 0.2},
               {"voronoi", 0.3}, {"export", 0.1}, {"total", 2}};
  d.peak_memory_mb = 42;
  const json r = make_report(d);

  const std::set<std::string> top{"input",   "refinement", "seeds",     "mesh",
                                  "quality", "conformity", "timings_s", "peak_memory_mb"};
  for (const auto& k : top) EXPECT_TRUE(r.contains(k)) << k;
  EXPECT_TRUE(r.contains("config"));
  EXPECT_EQ(r["input"]["files"], json::array({"city.obj"}));
  EXPECT_EQ(r["input"]["triangles"], 12);
  EXPECT_EQ(r["input"]["patches"]["Top"], 10);
  for (const char* k :
       {"converged", "iterations", "surface_triangles", "uncovered_triangles", "history"})
    EXPECT_TRUE(r["refinement"].contains(k)) << k;
  EXPECT_EQ(r["refinement"]["iterations"], 2);
  ASSERT_EQ(r["refinement"]["history"].size(), 2u);
  EXPECT_EQ(keys(r["refinement"]["history"][0]).count("uncovered_triangles"), 1u);
  for (const char* k : {"iteration", "triangles", "uncovered_triangles", "seconds"})
    EXPECT_TRUE(r["refinement"]["history"][1].contains(k)) << k;
  EXPECT_EQ(r["seeds"], (json{{"surface", 80}, {"interior", 3}}));
  EXPECT_EQ(r["mesh"]["points"], 27);
  EXPECT_EQ(r["mesh"]["faces"], 36);
  EXPECT_EQ(r["mesh"]["internal_faces"], 12);
  EXPECT_EQ(r["mesh"]["cells"], 8);
  EXPECT_EQ(r["mesh"]["boundary_faces"], (json{{"Terrain", 4}, {"Top", 4}, {"Sides", 16}}));
  for (const char* k : {"max_non_orthogonality_deg", "mean_non_orthogonality_deg", "max_skewness",
                        "min_cell_volume", "max_cell_volume", "max_neighbour_volume_ratio"})
    EXPECT_TRUE(r["quality"].contains(k)) << k;
  for (const char* k : {"volume_relative_error", "patch_area_relative_error", "hausdorff_relative"})
    EXPECT_TRUE(r["conformity"].contains(k)) << k;
  EXPECT_EQ(keys(r["timings_s"]),
            (std::set<std::string>{"load", "refine", "seeds", "voronoi", "export", "total"}));
  EXPECT_EQ(r["peak_memory_mb"], 42.0);
  EXPECT_NE(r["config"]["input"].dump().find("city.obj"), std::string::npos) << r["config"];
}

TEST(ExportReport, StagesThatDidNotRunAreNull) {
  ReportData d;
  d.stopped_after = "refine";
  d.refinement.ran = true;
  d.seeds_surface = 10;
  const json r = make_report(d);
  EXPECT_TRUE(r["mesh"].is_null());
  EXPECT_TRUE(r["quality"].is_null());
  EXPECT_TRUE(r["conformity"].is_null());
  EXPECT_TRUE(r["seeds"]["interior"].is_null());
  EXPECT_EQ(r["seeds"]["surface"], 10);
  EXPECT_EQ(r["stopped_after"], "refine");
  EXPECT_TRUE(r["timings_s"]["voronoi"].is_null());
  EXPECT_TRUE(r["timings_s"].contains("total"));
}

TEST(ExportReport, BoundaryNamingFollowsCaseFileThenCity4cfd) {
  CaseConfig config;
  EXPECT_EQ(boundary_naming(config, "Terrain").type, "wall");
  EXPECT_EQ(boundary_naming(config, "Buildings_LoD13").type, "wall");
  EXPECT_EQ(boundary_naming(config, "Water").type, "wall");
  EXPECT_EQ(boundary_naming(config, "Vegetation").type, "wall");
  EXPECT_EQ(boundary_naming(config, "Top").type, "patch");
  EXPECT_EQ(boundary_naming(config, "Side_1").type, "patch");
  EXPECT_EQ(boundary_naming(config, "Front").name, "Front");
  PatchParams inlet;
  inlet.boundary_type = "patch";
  inlet.boundary_name = "inlet";
  config.patches["Front"] = inlet;
  PatchParams sym;
  sym.boundary_type = "symmetry";
  config.patches["Side_*"] = sym;
  EXPECT_EQ(boundary_naming(config, "Front").name, "inlet");
  EXPECT_EQ(boundary_naming(config, "Side_2").type, "symmetry");
  EXPECT_EQ(boundary_naming(config, "Side_2").name, "Side_2");
}

TEST(ExportProgress, PlainLinesForLogsAndABarForTerminals) {
  for (bool terminal : {false, true}) {
    std::FILE* f = std::tmpfile();
    ASSERT_NE(f, nullptr);
    ConsoleProgress p(f, terminal);
    p.stage_begin("refine");
    p.stage_progress(-1, "iteration 1: 5 uncovered of 12 triangles");
    p.stage_end("refine", 1.5);
    p.stage_begin("voronoi");
    p.stage_progress(0.5, "");
    p.note("warning: something");
    p.stage_end("voronoi", 0.25);
    std::rewind(f);
    std::string out;
    char buf[512];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    std::fclose(f);
    EXPECT_NE(out.find("refine   done in 1.50 s\n"), std::string::npos) << out;
    EXPECT_NE(out.find("voronoi  done in 0.25 s\n"), std::string::npos) << out;
    EXPECT_NE(out.find("warning: something\n"), std::string::npos) << out;
    if (terminal) {
      EXPECT_NE(out.find('\r'), std::string::npos) << out;
      EXPECT_NE(out.find("[###############...............] 50%"), std::string::npos) << out;
    } else {
      EXPECT_EQ(out.find('\r'), std::string::npos) << out;
      EXPECT_NE(out.find("refine ...\n"), std::string::npos) << out;
    }
  }
}

TEST(ExportProgress, PeakMemoryIsMeasured) {
  const double before = peak_memory_mb();
  EXPECT_GT(before, 1.0);  // a running gtest binary uses more than 1 MiB
  std::vector<char> block(64u << 20, 1);
  volatile char sink = block[12345];
  (void)sink;
  EXPECT_GE(peak_memory_mb(), before + 60);
}
