// End to end (issue 8): a City4CFD-named box with a building, the wind case
// written by write_wind_case(), and OpenFOAM's simpleFoam run on it for a
// fixed number of iterations. Asserts what a user looks at in the log: no
// fatal error, no NaN, bounded continuity errors, falling residuals.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/export/polymesh_writer.h"
#include "core/windcase/wind_case.h"
#include "tests/unit/wind_box_mesh.h"

namespace urbanvoro {
namespace {

namespace fs = std::filesystem;

constexpr int kIterations = 30;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Values of `name` in the log, one per match, in order.
std::vector<double> values_after(const std::string& log, const std::string& pattern) {
  std::vector<double> out;
  const std::regex re(pattern + R"(\s*([-+0-9.eE]+|nan|-?inf))");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), re); it != std::sregex_iterator();
       ++it)
    out.push_back(std::strtod((*it)[1].str().c_str(), nullptr));
  return out;
}

// The first value of `pattern` after each "Time = N" line: one per iteration.
std::vector<double> per_iteration(const std::string& log, const std::string& pattern) {
  std::vector<double> out;
  std::size_t pos = 0;
  while ((pos = log.find("\nTime = ", pos)) != std::string::npos) {
    const std::size_t next = log.find("\nTime = ", pos + 1);
    const std::string block =
        log.substr(pos, next == std::string::npos ? std::string::npos : next - pos);
    const auto v = values_after(block, pattern);
    if (!v.empty()) out.push_back(v.front());
    pos += 1;
  }
  return out;
}

bool contains_nan(const std::string& text) {
  static const std::regex re(R"((^|[^A-Za-z_])(nan|NaN|-nan)([^A-Za-z_]|$))");
  return std::regex_search(text, re);
}

struct Options {
  bool decompose = false;  // also run decomposePar on the case
  bool dual = false;       // replace the hex cells by polyDualMesh's polyhedra
  bool to_vtk = false;     // also convert the result with foamToVTK
};

class WindSimpleFoam : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("wind_e2e_" + std::to_string(::getpid()) + "_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure() && !std::getenv("URBANVORO_KEEP_E2E")) fs::remove_all(dir_);
  }

  // Runs an OpenFOAM tool in the case folder with its output in `log`.
  int foam(const std::string& tool_and_args, const std::string& log) {
    const std::string cmd = "cd '" + dir_.string() +
                            "' && WM_PROJECT_DIR=/usr/share/openfoam " URBANVORO_FOAM_BIN_DIR "/" +
                            tool_and_args + " > " + log + " 2>&1";
    return std::system(cmd.c_str());
  }

  // Meshes, writes the case, runs simpleFoam, checks the run.
  void run_and_check(PolyMesh mesh, const WindParams& wind, Options opt = Options()) {
    prepare_wind_mesh(mesh, wind);
    write_polymesh(mesh, dir_);
    WindCaseInputs inputs = wind_case_inputs(mesh, wind);
    inputs.wind.iterations = kIterations;
    write_wind_case(dir_, inputs);  // also the system/ files the tools need
    if (opt.dual) {
      // The dual keeps the boundary surface and its patches (so the patch
      // summaries of `mesh` still hold) but its cells are polyhedra.
      ASSERT_EQ(foam("polyDualMesh 60 -overwrite -concaveMultiCells", "log.polyDualMesh"), 0)
          << slurp(dir_ / "log.polyDualMesh");
    }

    // Our measure of non-orthogonality (which picks the correctors) is
    // OpenFOAM's: compare with checkMesh on the written mesh.
    ASSERT_EQ(foam("checkMesh", "log.checkMesh"), 0) << slurp(dir_ / "log.checkMesh");
    const std::string check_log = slurp(dir_ / "log.checkMesh");
    EXPECT_NE(check_log.find("Mesh OK."), std::string::npos) << check_log;
    const auto non_ortho = values_after(check_log, R"(Mesh non-orthogonality Max:)");
    ASSERT_EQ(non_ortho.size(), 1u) << check_log;
    const auto cells = values_after(check_log, R"(\n\s+cells:)");
    ASSERT_FALSE(cells.empty()) << check_log;
    if (opt.dual) {
      const auto polyhedra = values_after(check_log, R"(polyhedra:)");
      ASSERT_EQ(polyhedra.size(), 1u);
      EXPECT_GT(polyhedra[0], 100) << "polyDualMesh made too few polyhedra to matter";
      // Written again for the dual's cells (replacing the fields polyDualMesh mapped).
      inputs.max_non_orthogonality_deg = non_ortho[0];
      write_wind_case(dir_, inputs);
    } else {
      EXPECT_NEAR(inputs.max_non_orthogonality_deg, non_ortho[0], 1e-3);
    }

    std::cout << "[ wind e2e ] cells " << cells[0] << "\n";
    run_simplefoam_and_check(wind, opt);
  }

  // Runs simpleFoam on the case in dir_ and checks that it ran and converges.
  void run_simplefoam_and_check(const WindParams& wind, Options opt = Options()) {
    const int rc = foam("simpleFoam", "log.simpleFoam");
    const std::string log = slurp(dir_ / "log.simpleFoam");
    ASSERT_EQ(rc, 0) << "simpleFoam failed; log in " << dir_ << "\n"
                     << log.substr(log.size() > 4000 ? log.size() - 4000 : 0);
    EXPECT_EQ(log.find("FOAM FATAL"), std::string::npos) << log;
    EXPECT_FALSE(contains_nan(log)) << "NaN in the log";
    EXPECT_NE(log.find("End"), std::string::npos);

    // Continuity errors: finite and small (a diverging run grows them by
    // orders of magnitude within a few iterations).
    const auto continuity = values_after(log, R"(time step continuity errors : sum local =)");
    ASSERT_GE(continuity.size(), 10u) << "fewer than 10 iterations ran";
    const double worst = *std::max_element(continuity.begin(), continuity.end());
    ASSERT_TRUE(std::isfinite(worst));
    EXPECT_LT(worst, 1e-2) << "continuity errors grew: the run diverges";

    // Initial residuals fall: the last iteration's below the third's.
    for (const char* field : {"Ux", "p"}) {
      const auto r =
          per_iteration(log, std::string("Solving for ") + field + R"(, Initial residual =)");
      ASSERT_GE(r.size(), 10u) << field;
      EXPECT_LT(r.back(), r[2]) << field << ": initial residual " << r[2] << " after 3 iterations, "
                                << r.back() << " after " << r.size();
      std::cout << "[ wind e2e ] " << field << " initial residual: iteration 3 " << r[2]
                << ", iteration " << r.size() << " " << r.back() << "\n";
    }
    std::cout << "[ wind e2e ] max continuity sum local " << worst << "\n";

    if (opt.to_vtk) {
      // What the README tells users to run to look at the result in ParaView.
      ASSERT_EQ(foam("foamToVTK", "log.foamToVTK"), 0) << slurp(dir_ / "log.foamToVTK");
      EXPECT_TRUE(fs::is_directory(dir_ / "VTK"));
    }
    if (opt.decompose) {
      // The parallel set-up the case promises: decomposePar splits it.
      ASSERT_EQ(foam("decomposePar -force", "log.decomposePar"), 0)
          << slurp(dir_ / "log.decomposePar");
      for (int i = 0; i < wind.processors; ++i)
        EXPECT_TRUE(fs::exists(dir_ / ("processor" + std::to_string(i)) / "constant" / "polyMesh"));
    }

    // The last written time holds finite fields.
    fs::path last;
    double last_time = 0;
    for (const auto& e : fs::directory_iterator(dir_)) {
      char* end = nullptr;
      const std::string name = e.path().filename().string();
      const double t = std::strtod(name.c_str(), &end);
      if (e.is_directory() && end != name.c_str() && *end == '\0' && t > last_time) {
        last_time = t;
        last = e.path();
      }
    }
    ASSERT_FALSE(last.empty()) << "simpleFoam wrote no time directory";
    for (const char* f : {"U", "p", "k", "epsilon", "nut"}) {
      ASSERT_TRUE(fs::exists(last / f)) << (last / f);
      EXPECT_FALSE(contains_nan(slurp(last / f))) << "NaN in " << (last / f);
    }
  }

  fs::path dir_;
};

windtest::BoxSpec city_box() {
  windtest::BoxSpec s;  // 20 x 10 x 10 cells of 10 m
  s.b0 = {6, 4, 0};
  s.b1 = {8, 6, 3};  // a 20 m x 20 m x 30 m building
  return s;
}

TEST_F(WindSimpleFoam, BoxWithBuildingFlowPlusX) {
  run_and_check(windtest::make_box_mesh(city_box()), WindParams{}, {false, false, /*to_vtk=*/true});
}

// Polyhedral cells (polyDualMesh of the box: hundreds of polyhedra around
// the building and the domain edges), the cell shape UrbanVoro writes.
TEST_F(WindSimpleFoam, PolyhedralDualMeshFlowMinusY) {
  WindParams w;
  w.flow_direction = {0, -1, 0};
  run_and_check(windtest::make_box_mesh(city_box()), w, {false, /*dual=*/true, false});
}

// A round-domain style single Sides patch, split by the flow, with oblique
// wind and non-orthogonal cells (so the corrector and limiter paths run).
TEST_F(WindSimpleFoam, SingleSidesPatchObliqueFlowShearedCells) {
  windtest::BoxSpec s = city_box();
  s.single_sides = true;
  s.map = [](const Vec3& p) { return Vec3{p.x + 0.9 * p.y, p.y, p.z}; };  // 42° non-orthogonal
  WindParams w;
  w.flow_direction = {1, 0.3, 0};
  w.processors = 2;
  run_and_check(windtest::make_box_mesh(s), w, {/*decompose=*/true, false, false});
}

// The acceptance of issue 8: UrbanVoro's own Voronoi mesh of the bundled
// urban sample, written with --wind-case, runs in simpleFoam and converges.
TEST_F(WindSimpleFoam, UrbanVoroMeshOfTheBundledSample) {
  const std::string cmd = std::string("'" URBANVORO_BIN_DIR "/urbanvoro' mesh '") +
                          URBANVORO_SOURCE_DIR "/assets/samples/two_buildings/case.json' -o '" +
                          dir_.string() + "' --wind-case --quiet";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* f : {"0/U", "0/p", "0/k", "0/epsilon", "0/nut", "system/decomposeParDict",
                        "constant/polyMesh/owner"})
    ASSERT_TRUE(fs::exists(dir_ / f)) << f;
  run_simplefoam_and_check(WindParams{});
}

}  // namespace
}  // namespace urbanvoro
