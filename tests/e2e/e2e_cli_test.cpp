// `urbanvoro mesh` as a user meets it when something is wrong: the exit
// status says what kind of problem, the message says where, and nothing is
// left half-written.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "e2e_util.h"

namespace fs = std::filesystem;
using namespace urbanvoro;

namespace {

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

const fs::path kData = URBANVORO_DATA_DIR;

}  // namespace

TEST(E2eCli, InvalidInputExitsThreeWithDiagnosticsAndWritesNothing) {
  const fs::path scratch = e2e::fresh_dir("cli_invalid");
  const auto r = e2e::run(e2e::urbanvoro() + " mesh " + e2e::quote(kData / "bad/open_cube.off") +
                              " -o " + e2e::quote(scratch / "case"),
                          scratch);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("open_cube.off"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("error:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch / "case"));
  EXPECT_EQ(entries(scratch), 2u) << "only the captured stdout/stderr";
  fs::remove_all(scratch);
}

TEST(E2eCli, MissingInputFileExitsThree) {
  const fs::path scratch = e2e::fresh_dir("cli_missing");
  const auto r = e2e::run(e2e::urbanvoro() + " mesh " + e2e::quote(scratch / "nope.obj") + " -o " +
                              e2e::quote(scratch / "case"),
                          scratch);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("nope.obj"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch / "case"));
  fs::remove_all(scratch);
}

TEST(E2eCli, UsageErrorsExitTwo) {
  const fs::path scratch = e2e::fresh_dir("cli_usage");
  const std::string cube = e2e::quote(kData / "plc/cube.off");
  auto r = e2e::run(e2e::urbanvoro() + " mesh " + cube, scratch);  // no -o
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--output"), std::string::npos) << r.err;
  r = e2e::run(e2e::urbanvoro() + " mesh " + cube + " -o x --stop-after voronoi", scratch);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = e2e::run(e2e::urbanvoro() + " mesh " + cube + " -o x --threads -3", scratch);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists("x"));
  fs::remove_all(scratch);
}

TEST(E2eCli, BadCaseFileExitsTwoNamingTheKey) {
  const fs::path scratch = e2e::fresh_dir("cli_case");
  {
    std::ofstream f(scratch / "case.json");
    f << "{ \"input\": \"" << (kData / "plc/cube.off").string()
      << "\", \"refinement\": { \"lipschitz\": 7 } }\n";
  }
  const auto r = e2e::run(e2e::urbanvoro() + " mesh " + e2e::quote(scratch / "case.json") + " -o " +
                              e2e::quote(scratch / "out"),
                          scratch);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("lipschitz"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch / "out"));
  fs::remove_all(scratch);
}

TEST(E2eCli, SizingThatCannotFitInMemoryExitsTwoNamingTheKeyBeforeRefining) {
  // A typo in the sizing (1e-12 instead of 1e-2) would ask for ~1e13 surface
  // triangles: the user must hear which key to change, not see an OOM kill.
  const fs::path scratch = e2e::fresh_dir("cli_scale");
  {
    std::ofstream f(scratch / "case.json");
    f << "{ \"input\": \"" << (kData / "plc/cube.off").string()
      << "\", \"patch_defaults\": { \"max_triangle_area\": 1e-12 } }\n";
  }
  const auto r = e2e::run(e2e::urbanvoro() + " mesh " + e2e::quote(scratch / "case.json") + " -o " +
                              e2e::quote(scratch / "out"),
                          scratch);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/patch_defaults/max_triangle_area"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("raise max_triangle_area"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch / "out"));
  fs::remove_all(scratch);
}

TEST(E2eCli, UnwritableOutputExitsTwoBeforeAnyWork) {
  const fs::path scratch = e2e::fresh_dir("cli_output");
  { std::ofstream(scratch / "a_file") << "x"; }
  const auto r = e2e::run(e2e::urbanvoro() + " mesh " + e2e::quote(kData / "plc/cube.off") +
                              " -o " + e2e::quote(scratch / "a_file" / "case"),
                          scratch);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("a_file"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bug"), std::string::npos) << "an output problem is not a bug: " << r.err;
  EXPECT_EQ(entries(scratch), 3u);
  fs::remove_all(scratch);
}

TEST(E2eCli, StopAfterRefineWritesSurfaceSpheresSeedPairsAndReport) {
  const fs::path scratch = e2e::fresh_dir("cli_stop_refine");
  const fs::path out = scratch / "case";
  const auto r = e2e::run(e2e::urbanvoro() + " mesh " + e2e::quote(kData / "plc/cube.off") +
                              " -o " + e2e::quote(out) + " --stop-after refine",
                          scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"refined_surface.obj", "spheres.csv", "seed_pairs.csv", "report.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "constant"));
  const auto report = nlohmann::json::parse(e2e::slurp(out / "report.json"));
  EXPECT_EQ(report["stopped_after"], "refine");
  EXPECT_TRUE(report["mesh"].is_null());
  const auto& history = report["refinement"]["history"];
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history.back()["iteration"], report["refinement"]["iterations"]);
  // One sphere line per refined vertex, one seed-pair line per valid triangle.
  const std::string spheres = e2e::slurp(out / "spheres.csv");
  const std::string obj = e2e::slurp(out / "refined_surface.obj");
  std::size_t vertices = 0;
  for (std::size_t p = obj.find("\nv "); p != std::string::npos; p = obj.find("\nv ", p + 1))
    ++vertices;
  EXPECT_EQ(static_cast<std::size_t>(std::count(spheres.begin(), spheres.end(), '\n')),
            vertices + 1);
  const std::string pairs = e2e::slurp(out / "seed_pairs.csv");
  EXPECT_EQ(report["seeds"]["surface"].get<std::size_t>(),
            2 * static_cast<std::size_t>(std::count(pairs.begin(), pairs.end(), '\n') - 1));
  // Plain progress lines when stdout is not a terminal.
  EXPECT_NE(r.out.find("refine"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << "no bar redraws in a log";
  fs::remove_all(scratch);
}

TEST(E2eCli, UnconvergedSurfaceWhoseMeshIsInvalidWritesNoPolyMeshAndSaysWhatToChange) {
  // fandisk.off converges in 20 iterations (refine_data_test); stopped after
  // 4 it has 51 uncovered triangles in 16 regions, and the Voronoi mesh of
  // that surface has a zero-area face (measured; after 2 iterations the
  // mesh happens to be valid and is written). The user must get the
  // refinement outputs and a report that say where, no polyMesh, and advice
  // naming the keys — not "internal error". If that mesh becomes valid one
  // day, this test needs another non-converging input. (It used a radius
  // floor of 3e-5 until the ranked C3 rule let fandisk converge above it.)
  const fs::path scratch = e2e::fresh_dir("cli_unconverged");
  const fs::path out = scratch / "case";
  {
    std::ofstream f(scratch / "fandisk.json");
    f << "{ \"input\": \"" << (kData / "plc/fandisk.off").string()
      << "\", \"refinement\": { \"max_iterations\": 4 } }\n";
  }
  const auto r = e2e::run(e2e::urbanvoro() + " mesh " + e2e::quote(scratch / "fandisk.json") +
                              " -o " + e2e::quote(out) + " --quiet",
                          scratch);
  ASSERT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("did not converge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("max_triangle_area"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("case file:"), std::string::npos) << "not a mistake in a file: " << r.err;
  EXPECT_EQ(r.err.find("internal"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "constant" / "polyMesh"));
  for (const char* f : {"refined_surface.obj", "spheres.csv", "seed_pairs.csv", "report.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto report = nlohmann::json::parse(e2e::slurp(out / "report.json"));
  EXPECT_FALSE(report["refinement"]["converged"].get<bool>());
  EXPECT_FALSE(report["refinement"]["non_converging_regions"].empty())
      << report["refinement"].dump(1);
  EXPECT_FALSE(report["mesh_error"]["problems"].empty()) << report.dump(1).substr(0, 2000);
  fs::remove_all(scratch);
}
