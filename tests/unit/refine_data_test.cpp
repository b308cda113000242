// Refinement of the shared test geometry to convergence (issue 3 acceptance),
// checked by the independent brute-force verifier of refine_fixtures.h.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "refine_fixtures.h"

using namespace urbanvoro;
using namespace urbanvoro::testing;

namespace {

std::filesystem::path data(const std::string& rel) {
  return std::filesystem::path(URBANVORO_DATA_DIR) / rel;
}

struct Case {
  std::string path;
  double sizing_factor;  // 1 = automatic sizing, 0.5 = halved
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.path << " ×" << c.sizing_factor;
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = std::filesystem::path(info.param.path).stem().string();
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n + (info.param.sizing_factor < 1 ? "_halved" : "");
}

class RefineData : public ::testing::TestWithParam<Case> {};

TEST_P(RefineData, ConvergesWithoutCoveredSeeds) {
  const Case& c = GetParam();
  const std::filesystem::path p = c.path.rfind("assets/", 0) == 0
                                      ? std::filesystem::path(URBANVORO_SOURCE_DIR) / c.path
                                      : data(c.path);
  if (!std::filesystem::exists(p)) GTEST_SKIP() << p << " not present";
  const Domain d = load_domain(p);
  CaseConfig cfg;
  if (c.sizing_factor != 1)
    cfg.patch_defaults.max_triangle_area =
        Refiner::automatic_max_triangle_area(d) * c.sizing_factor;
  Refiner r(d, cfg);
  const bool verbose = std::getenv("REFINE_VERBOSE") != nullptr;
  r.run(-1, nullptr, [&](const IterationReport& it) {
    if (verbose)
      std::printf(
          "it %3d  tri %7zu  uncov %6zu  covered %5zu  oversized %6zu  open %4zu  flips %6zu  "
          "shrunk %5zu "
          "rounds %3d  rmin %.3g  %.3fs\n",
          it.iteration, it.triangles, it.uncovered_triangles, it.covered_seeds,
          it.oversized_triangles, it.open_protected_edges, it.flips, it.shrunk_spheres,
          it.shrink_rounds, it.min_radius, it.seconds);
  });
  const auto snap = r.snapshot();
  if (verbose) {
    std::printf("stop: %s\n", r.stop_reason().c_str());
    for (const auto& reg : snap->non_converging)
      std::printf("  region: %zu triangles at (%.4g, %.4g, %.4g) patch %s, limited by %s\n",
                  reg.triangles, reg.center.x, reg.center.y, reg.center.z,
                  snap->surface.patch_names[reg.patch].c_str(), to_string(reg.condition));
  }
  expect_converged_on_the_input(r, d, cfg.patch_defaults.sharp_angle_deg);
}

INSTANTIATE_TEST_SUITE_P(
    Shared, RefineData,
    ::testing::Values(
        Case{"plc/cube.off", 1}, Case{"plc/cube.off", 0.5}, Case{"plc/sphere966.off", 1},
        Case{"plc/sphere966.off", 0.5}, Case{"city4cfd/single_building.obj", 1},
        Case{"city4cfd/single_building.obj", 0.5}, Case{"city4cfd/box_building_water.obj", 1},
        Case{"city4cfd/box_building_water.obj", 0.5}, Case{"city4cfd/block_3x3_water.obj", 1},
        Case{"city4cfd/block_3x3_water.obj", 0.5},
        Case{"assets/samples/two_buildings/two_buildings.obj", 1},
        Case{"assets/samples/two_buildings/two_buildings.obj", 0.5}),
    case_name);

INSTANTIATE_TEST_SUITE_P(Parts, RefineData,
                         ::testing::Values(Case{"plc/cube-meshed.off", 1},
                                           Case{"plc/cube-meshed.off", 0.5},
                                           Case{"plc/cross.off", 1}, Case{"plc/cross.off", 0.5}),
                         case_name);

// The hard stretch (issue 3): mechanical parts whose faceted curved patches
// meet flat ones at small angles (part: two protected edges turning 13°;
// joint: a faceted cylinder; fandisk: a corner where two protected edges meet
// at 19°, next to a crease that fades out so that one smooth region lies on
// both sides of it). They converge since failing triangles get a vertex at
// their power centre (refiner.cpp, split()) and, for fandisk, since C1/C2 use
// local co-smoothness in regions that wrap around a crease (local_c1()).
// Verbose:
//   REFINE_VERBOSE=1 refine_data_test --gtest_filter='Stretch*'
INSTANTIATE_TEST_SUITE_P(Stretch, RefineData,
                         ::testing::Values(Case{"plc/part.off", 1}, Case{"plc/part.off", 0.5},
                                           Case{"plc/u.off", 1}, Case{"plc/u.off", 0.5},
                                           Case{"plc/oblong.off", 1}, Case{"plc/oblong.off", 0.5},
                                           Case{"plc/joint.off", 1}, Case{"plc/joint.off", 0.5},
                                           Case{"plc/fandisk.off", 1},
                                           Case{"plc/fandisk.off", 0.5}),
                         case_name);

// The power-centre insertion (split()) walks the mesh and changes it in
// sequence; the converged surface of a case that needs it everywhere must
// still be the same bit for bit whatever the thread count.
TEST(RefineDataDeterminism, PartConvergesIdenticallyWithOneAndTwoThreads) {
  const std::filesystem::path p = data("plc/part.off");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << p << " not present";
  const Domain d = load_domain(p);
  expect_converges_identically_on_one_and_two_threads(d, CaseConfig{});
}

}  // namespace
