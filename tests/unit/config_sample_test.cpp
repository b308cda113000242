// The bundled samples (assets/samples/*): each case loads, its patch entries
// all name patches of its OBJ, and the OBJ is what scripts/make_sample.py
// promises -- a closed, consistently oriented 2-manifold with normals out of
// the fluid, City4CFD group order, Water coplanar with Terrain, and the
// enclosed volume of the box minus the buildings. The volume is checked two
// independent ways: the divergence theorem over all faces, and the bounding
// box minus the roofs' area times their height above the terrain (the
// buildings are prisms standing on flat terrain).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/config/case_file.h"
#include "core/domain/domain.h"
#include "core/io/read.h"

namespace fs = std::filesystem;
using namespace urbanvoro;

namespace {

struct Obj {
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<int, 3>> f;
  std::vector<std::string> face_group;
  std::vector<std::string> group_order;
};

// Just enough OBJ for the generator's output (v, g, f i j k); the project's
// reader has its own tests.
Obj read_obj(const fs::path& p) {
  Obj obj;
  std::ifstream in(p);
  std::string line, group = "default";
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      std::array<double, 3> x{};
      s >> x[0] >> x[1] >> x[2];
      obj.v.push_back(x);
    } else if (tag == "g") {
      s >> group;
      obj.group_order.push_back(group);
    } else if (tag == "f") {
      std::array<int, 3> t{};
      s >> t[0] >> t[1] >> t[2];
      for (int& i : t) --i;
      obj.f.push_back(t);
      obj.face_group.push_back(group);
    }
  }
  return obj;
}

std::array<double, 3> sub(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
std::array<double, 3> cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

std::vector<fs::path> sample_cases() {
  std::vector<fs::path> cases;
  for (const auto& entry :
       fs::directory_iterator(fs::path(URBANVORO_SOURCE_DIR) / "assets/samples"))
    if (fs::exists(entry.path() / "case.json")) cases.push_back(entry.path() / "case.json");
  std::sort(cases.begin(), cases.end());
  return cases;
}

}  // namespace

TEST(ConfigSample, TheBundledSamplesExist) {
  auto cases = sample_cases();
  ASSERT_GE(cases.size(), 2u);
  EXPECT_TRUE(
      fs::exists(fs::path(URBANVORO_SOURCE_DIR) / "assets/samples/two_buildings/case.json"));
}

TEST(ConfigSample, EachCaseLoadsAndItsPatchEntriesMatchItsSurface) {
  for (const auto& case_path : sample_cases()) {
    SCOPED_TRACE(case_path.string());
    CaseConfig c = load_case_file(case_path);  // also checks that the input exists
    ASSERT_EQ(c.inputs.size(), 1u);
    EXPECT_EQ(c.inputs[0].parent_path(), fs::absolute(case_path.parent_path()).lexically_normal());
    Obj obj = read_obj(c.inputs[0]);
    EXPECT_TRUE(unmatched_patch_keys(c, obj.group_order).empty());
    // Sizing is set explicitly so refinement of a sample is quick.
    EXPECT_GT(c.patch_defaults.max_triangle_area, 0.0);
    for (const auto& g : obj.group_order) EXPECT_GT(c.params_for(g).max_triangle_area, 0.0) << g;
  }
}

TEST(ConfigSample, EachSurfaceIsAClosedOrientedManifoldDomain) {
  for (const auto& case_path : sample_cases()) {
    SCOPED_TRACE(case_path.string());
    Obj obj = read_obj(load_case_file(case_path).inputs[0]);
    ASSERT_GT(obj.f.size(), 0u);
    EXPECT_LE(obj.f.size(), 500u);  // small: a quick sample

    // City4CFD group order, surface layers last.
    const std::vector<std::string> city4cfd = {"Terrain", "Buildings", "Side_1", "Back",
                                               "Side_2",  "Front",     "Top",    "Water"};
    std::vector<std::string> expected;
    for (const auto& g : city4cfd)
      if (std::find(obj.group_order.begin(), obj.group_order.end(), g) != obj.group_order.end())
        expected.push_back(g);
    EXPECT_EQ(obj.group_order, expected);

    // Closed and consistently oriented: every directed edge once, its reverse once.
    std::map<std::pair<int, int>, int> directed;
    for (const auto& t : obj.f) {
      for (int i : t) ASSERT_TRUE(i >= 0 && i < static_cast<int>(obj.v.size()));
      for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
    }
    for (const auto& [e, n] : directed) {
      EXPECT_EQ(n, 1) << "edge " << e.first + 1 << "-" << e.second + 1;
      auto reverse = directed.find({e.second, e.first});
      EXPECT_TRUE(reverse != directed.end() && reverse->second == 1)
          << "edge " << e.first + 1 << "-" << e.second + 1 << " is a border or flips orientation";
    }
    // One shell of genus 0.
    const long edges = static_cast<long>(directed.size()) / 2;
    EXPECT_EQ(static_cast<long>(obj.v.size()) - edges + static_cast<long>(obj.f.size()), 2);

    std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const auto& p : obj.v)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    const double terrain_z = lo[2];

    double volume = 0, roofs = 0;
    for (std::size_t i = 0; i < obj.f.size(); ++i) {
      const auto& a = obj.v[obj.f[i][0]];
      const auto& b = obj.v[obj.f[i][1]];
      const auto& c = obj.v[obj.f[i][2]];
      volume += dot(a, cross(b, c)) / 6.0;
      const auto n = cross(sub(b, a), sub(c, a));
      const std::string& g = obj.face_group[i];
      // Normals out of the fluid.
      if (g == "Terrain" || g == "Water") {
        EXPECT_LT(n[2], 0) << g;
        EXPECT_TRUE(a[2] == terrain_z && b[2] == terrain_z && c[2] == terrain_z) << g;
      }
      // The sides: outward normal along one axis, with this sign.
      static const std::map<std::string, std::pair<int, double>> sides = {{"Top", {2, 1.0}},
                                                                          {"Front", {0, -1.0}},
                                                                          {"Back", {0, 1.0}},
                                                                          {"Side_1", {1, -1.0}},
                                                                          {"Side_2", {1, 1.0}}};
      if (auto it = sides.find(g); it != sides.end()) {
        EXPECT_GT(n[it->second.first] * it->second.second, 0) << g;
      }
      if (g == "Buildings" && n[2] != 0) {
        EXPECT_LT(n[2], 0);  // a roof: the fluid is above it
        roofs += 0.5 * std::fabs(n[2]) * (a[2] - terrain_z);
      }
    }
    const double box = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    EXPECT_GT(roofs, 0);
    EXPECT_NEAR(volume, box - roofs, 1e-9 * box);
  }
}

// The project's reader, with the options the case implies, sees the same
// patches in the same order and the same faces as the generator wrote.
TEST(ConfigSample, TheReaderReadsEachSampleWithItsPatches) {
  for (const auto& case_path : sample_cases()) {
    SCOPED_TRACE(case_path.string());
    CaseConfig c = load_case_file(case_path);
    Obj obj = read_obj(c.inputs[0]);
    TriangleSoup soup = read_surface(c.inputs, read_options(c));
    EXPECT_EQ(soup.patch_names, obj.group_order);
    ASSERT_EQ(soup.triangles.size(), obj.f.size());
    std::map<std::string, std::size_t> faces_read, faces_written;
    for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
      ++faces_read[soup.patch_names[soup.triangle_patch[t]]];
      ++faces_written[obj.face_group[t]];
    }
    EXPECT_EQ(faces_read, faces_written);
  }
}

// The project's validation (issue 2's table) accepts each sample as it is:
// no error and no warning -- a re-orientation or duplicate-face warning
// would mean the generator got something wrong -- one shell, and the
// volume the sample was built with.
TEST(ConfigSample, ValidationAcceptsEachSampleWithoutWarnings) {
  for (const auto& case_path : sample_cases()) {
    SCOPED_TRACE(case_path.string());
    CaseConfig c = load_case_file(case_path);
    Obj obj = read_obj(c.inputs[0]);
    double volume = 0;
    for (const auto& t : obj.f) volume += dot(obj.v[t[0]], cross(obj.v[t[1]], obj.v[t[2]])) / 6.0;
    ValidationResult r = validate(read_surface(c.inputs, read_options(c)));
    for (const auto& d : r.diagnostics.items)
      EXPECT_EQ(d.severity, Severity::info) << d.kind << ": " << d.message;
    ASSERT_TRUE(r.valid());
    EXPECT_EQ(r.domain.shell_count, 1u);
    EXPECT_NEAR(r.domain.enclosed_volume, volume, 1e-9 * volume);
    EXPECT_EQ(r.domain.surface.triangles.size(), obj.f.size());
  }
}
