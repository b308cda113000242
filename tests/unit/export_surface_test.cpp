// Refined-surface outputs: OBJ groups per patch, CSVs with user coordinates
// that read back to the same doubles.
#include <gtest/gtest.h>

#include <charconv>
#include <fstream>
#include <sstream>

#include "core/export/surface_writers.h"
#include "export_test_meshes.h"

namespace fs = std::filesystem;
using namespace urbanvoro;

namespace {

// Unit cube: Terrain below (2 triangles), Walls elsewhere (10), outward.
RefinedSurface cube(Vec3 origin) {
  RefinedSurface s;
  s.origin = origin;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) s.vertices.push_back({0.1 * i, 0.1 * j, 0.1 * k});
  auto quad = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d,
                  std::uint32_t patch) {
    s.triangles.push_back({a, b, c});
    s.triangles.push_back({a, c, d});
    s.triangle_patch.push_back(patch);
    s.triangle_patch.push_back(patch);
  };
  s.patch_names = {"Walls", "Terrain"};
  quad(0, 2, 3, 1, 1);  // z = 0, normal -z
  quad(4, 5, 7, 6, 0);  // z = 1
  quad(0, 1, 5, 4, 0);  // y = 0
  quad(2, 6, 7, 3, 0);  // y = 1
  quad(0, 4, 6, 2, 0);  // x = 0
  quad(1, 3, 7, 5, 0);  // x = 1
  s.radius.assign(8, 0.03);
  return s;
}

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string f; std::getline(ss, f, sep);) out.push_back(f);
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

double num(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  EXPECT_EQ(r.ec, std::errc()) << s;
  return v;
}

}  // namespace

TEST(ExportSurface, ObjHasOneGroupPerPatchAndExactUserCoordinates) {
  const RefinedSurface s = cube({85000.1, 446000.2, 3.3});
  const fs::path dir = test::fresh_dir("obj");
  write_surface_obj(s, dir / "surface.obj");
  std::vector<Vec3> v;
  std::vector<std::array<std::uint32_t, 3>> t;
  std::map<std::string, int> per_group;
  std::string group;
  for (const auto& l : lines(dir / "surface.obj")) {
    const auto f = split(l, ' ');
    if (f[0] == "v") v.push_back({num(f[1]), num(f[2]), num(f[3])});
    if (f[0] == "g") group = f[1];
    if (f[0] == "f") {
      t.push_back({std::uint32_t(num(f[1]) - 1), std::uint32_t(num(f[2]) - 1),
                   std::uint32_t(num(f[3]) - 1)});
      ++per_group[group];
    }
  }
  ASSERT_EQ(v.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(v[i], s.vertices[i] + s.origin);
  EXPECT_EQ(per_group["Terrain"], 2);
  EXPECT_EQ(per_group["Walls"], 10);
  // Orientation survives: the enclosed volume stays positive.
  EXPECT_NEAR(enclosed_volume(v, t), 1e-3, 1e-12);
  EXPECT_NEAR(enclosed_volume(s.vertices, s.triangles), 1e-3, 1e-15);
  fs::remove_all(dir);
}

TEST(ExportSurface, SpheresSeedPairsAndSitesCsv) {
  const RefinedSurface s = cube({10, 20, 30});
  const fs::path dir = test::fresh_dir("csv");
  write_spheres_csv(s, {"C1", "lipschitz"}, dir / "spheres.csv");
  const auto sph = lines(dir / "spheres.csv");
  ASSERT_EQ(sph.size(), 9u);
  EXPECT_EQ(sph[0], "x,y,z,radius,limiting_condition");
  EXPECT_EQ(sph[1], "10,20,30,0.03,C1");
  EXPECT_EQ(sph[2], "10.1,20,30,0.03,lipschitz");
  EXPECT_EQ(split(sph[3], ',').back(), "");

  Sites sites;
  sites.seed_pairs.push_back({{0.05, 0.03, 0.01}, {0.05, 0.03, -0.01}, 0});
  sites.seed_pairs.push_back({{0.05, 0.05, 0.09}, {0.05, 0.05, 0.11}, 3});
  sites.interior = {{0.05, 0.05, 0.05}};
  write_seed_pairs_csv(s, sites.seed_pairs, dir / "seed_pairs.csv");
  const auto sp = lines(dir / "seed_pairs.csv");
  ASSERT_EQ(sp.size(), 3u);
  EXPECT_EQ(split(sp[1], ',')[1], "Terrain");
  EXPECT_EQ(split(sp[2], ',')[1], "Walls");
  EXPECT_EQ(num(split(sp[1], ',')[7]), -0.01 + 30);

  write_sites_csv(s, sites, dir / "sites.csv");
  const auto st = lines(dir / "sites.csv");
  ASSERT_EQ(st.size(), 6u);
  EXPECT_EQ(st[0], "x,y,z,kind,triangle,patch");
  EXPECT_EQ(split(st[1], ',')[3], "inside");
  EXPECT_EQ(split(st[2], ',')[3], "outside");
  EXPECT_EQ(split(st[4], ',')[5], "Walls");
  EXPECT_EQ(split(st[5], ','),
            (std::vector<std::string>{"10.05", "20.05", "30.05", "interior", "-1", ""}));
  fs::remove_all(dir);
}

TEST(ExportSurface, InconsistentSurfaceIsRefused) {
  RefinedSurface s = cube({0, 0, 0});
  s.triangles[3][1] = 42;
  const fs::path dir = test::fresh_dir("obj_bad");
  EXPECT_THROW(write_surface_obj(s, dir / "surface.obj"), std::invalid_argument);
  s = cube({0, 0, 0});
  s.radius.pop_back();
  EXPECT_THROW(write_spheres_csv(s, {}, dir / "spheres.csv"), std::invalid_argument);
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}
