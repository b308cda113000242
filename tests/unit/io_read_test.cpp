// read_surface (issue 2): folders and lists of files (City4CFD's
// output_separately), merging across files, local origin, .gz, path errors.
#include <gtest/gtest.h>
#include <zlib.h>

#include "io_test_util.h"

namespace urbanvoro {
namespace {

using test::count_patch;
using test::data_dir;
using test::expect_input_error;
using test::TempDir;

TEST(IoRead, PathErrors) {
  TempDir dir;
  InputError e = expect_input_error([&] { read_surface({dir.path() / "missing.obj"}); });
  EXPECT_EQ(e.file(), (dir.path() / "missing.obj").string());
  EXPECT_NE(e.reason().find("no such file"), std::string::npos);

  const auto txt = dir.write("notes.txt", "v 0 0 0\n");
  e = expect_input_error([&] { read_surface({txt}); });
  EXPECT_NE(e.reason().find("unsupported file type '.txt'"), std::string::npos) << e.reason();

  std::filesystem::create_directories(dir.path() / "empty");
  e = expect_input_error([&] { read_surface({dir.path() / "empty"}); });
  EXPECT_EQ(e.file(), (dir.path() / "empty").string());
  EXPECT_NE(e.reason().find("no .obj, .stl or .off files"), std::string::npos);

  e = expect_input_error([&] { read_surface({}); });
  EXPECT_NE(e.reason().find("no input"), std::string::npos);

  // An error inside a file of a folder names that file and line.
  dir.write("empty/a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  dir.write("empty/b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  e = expect_input_error([&] { read_surface({dir.path() / "empty"}); });
  EXPECT_EQ(e.file(), (dir.path() / "empty" / "b.obj").string());
  EXPECT_EQ(e.line(), 4u);
}

TEST(IoRead, SeveralFilesMergeVerticesAndNamePatches) {
  TempDir dir;
  // Two halves of a tetrahedron in two files without groups (patch = stem),
  // sharing three vertices by coordinate only; one OFF file with its stem.
  const auto a = dir.write("bottom.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 3 2\n");
  const auto b = dir.write("sides.obj",
                           "v 0 0 1\nv 1 0 0\nv 0 1 0\nv 0 0 0\n"
                           "g Sides\nf 4 2 1\nf 2 3 1\nf 3 4 1\n");
  TriangleSoup s = read_surface({a, b});
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"bottom", "Sides"}));
  EXPECT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.source_files, (std::vector<std::string>{a.string(), b.string()}));
  EXPECT_EQ(s.describe_source(0), a.string() + ":4");
  EXPECT_EQ(s.describe_source(3), b.string() + ":8");
  EXPECT_NEAR(test::signed_volume(s), 1.0 / 6.0, 1e-15);
  // Same result from the folder (name order).
  TriangleSoup f = read_surface({dir.path()});
  EXPECT_EQ(f.triangles, s.triangles);
  EXPECT_EQ(f.patch_names, s.patch_names);
}

TEST(IoRead, MergeTolerance) {
  TempDir dir;
  const auto a = dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const auto b = dir.write("b.obj", "v 0 0 1e-7\nv 1 0 0\nv 0 0 1\nf 1 2 3\n");
  ReadOptions exact;
  EXPECT_EQ(read_surface({a, b}, exact).points.size(), 5u);  // only (1,0,0) shared
  ReadOptions tol;
  tol.merge_tolerance = 1e-6;
  TriangleSoup s = read_surface({a, b}, tol);
  EXPECT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.triangles[1][0], 0u);  // merged into the first vertex (of a.obj)
  ReadOptions bad;
  bad.merge_tolerance = -1;
  expect_input_error([&] { read_surface({a}, bad); });
}

TEST(IoRead, ToleranceMergeMatchesBruteForce) {
  // Random clusters around lattice points, also across cell boundaries and
  // at negative coordinates: the hash grid must find what an O(n^2) scan finds.
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  TriangleSoup s;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 base{std::floor(uniform() * 20) - 10, std::floor(uniform() * 20) - 10,
                    std::floor(uniform() * 3)};
    s.points.push_back(base + Vec3{uniform(), uniform(), uniform()} * 0.004);
  }
  const double tol = 0.003;
  std::vector<std::uint32_t> expected(s.points.size());
  std::vector<std::uint32_t> reps;
  for (std::uint32_t i = 0; i < s.points.size(); ++i) {
    std::uint32_t found = i;
    double best = tol * tol;
    for (std::uint32_t r : reps) {
      const double d = squared_distance(s.points[i], s.points[r]);
      if (d <= best && (found == i || d < best || r < found)) {
        best = d;
        found = r;
      }
    }
    if (found == i) reps.push_back(i);
    expected[i] = found;
  }
  const std::vector<Vec3> before = s.points;
  for (std::uint32_t i = 0; i + 2 < s.points.size(); i += 3)
    s.triangles.push_back({i, i + 1, i + 2});
  merge_vertices(s, tol);
  EXPECT_EQ(s.points.size(), reps.size());
  EXPECT_LT(reps.size(), 2700u);  // the case does merge (not vacuous)
  EXPECT_GT(reps.size(), 1000u);  // and does not collapse lattice sites
  for (std::uint32_t i = 0; i + 2 < before.size(); i += 3)
    for (std::uint32_t k = 0; k < 3; ++k)
      ASSERT_EQ(s.points[s.triangles[i / 3][k]], before[expected[i + k]]) << i + k;
}

TEST(IoRead, LocalOriginRoundTripsUserCoordinates) {
  // Dutch national grid (RD): x ≈ 85 000, y ≈ 446 000, z small.
  const char* text =
      "v 85123.456789 446789.123456 0.5\n"
      "v 85223.456789 446789.123456 0.5\n"
      "v 85123.456789 446889.123457 0.5\n"
      "v 85123.456789 446789.123456 40.25\n"
      "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
  TempDir dir;
  const auto p = dir.write("rd.obj", text);
  TriangleSoup s = read_surface({p});
  EXPECT_EQ(s.origin.x, 85173.0);
  EXPECT_EQ(s.origin.y, 446839.0);
  EXPECT_EQ(s.origin.z, 0.0);  // 0.5 .. 40.25: not far from 0, not moved
  BoundingBox box;
  for (const Vec3& q : s.points) box.add(q);
  EXPECT_LT(box.diagonal(), 200.0);
  EXPECT_LT(std::abs(box.center().x), 1.0);
  // user_point gives back exactly what the file says.
  TriangleSoup raw = parse_obj(text, "rd.obj");
  ASSERT_EQ(raw.origin, (Vec3{0, 0, 0}));
  for (std::size_t i = 0; i < raw.points.size(); ++i)
    EXPECT_EQ(s.user_point(i), raw.points[i]) << i;

  ReadOptions keep;
  keep.local_origin = false;
  EXPECT_EQ(read_surface({p}, keep).origin, (Vec3{0, 0, 0}));
}

TEST(IoRead, OriginIsExactForAwkwardBoxes) {
  // Boxes close to zero, thin boxes, negative boxes: the origin never costs a bit.
  const std::vector<std::vector<Vec3>> clouds = {
      {{0.3, 1e-9, -7}, {1e5 + 0.1, 3, -5}},
      {{-446001.000001, -85000.7, 1e-300}, {-445999.25, -85000.1, 2}},
      {{12345.6789, 1.0000001, 100}, {12345.679, 1.0000002, 100.5}},
  };
  for (const auto& c : clouds) {
    TriangleSoup s;
    s.points = c;
    translate_to_local_origin(s);
    for (std::size_t i = 0; i < c.size(); ++i) EXPECT_EQ(s.user_point(i), c[i]);
  }
}

TEST(IoRead, GzipFiles) {
  TempDir dir;
  const auto p = dir.path() / "tet.obj.gz";
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng T\nf 1 3 2\nf 1 2 4\n";
  gzFile f = gzopen(p.string().c_str(), "wb");
  ASSERT_NE(f, nullptr);
  gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
  gzclose(f);
  TriangleSoup s = read_surface({p});
  EXPECT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.describe_source(1), p.string() + ":7");

  // A damaged archive: cut in the middle.
  std::string bytes;
  {
    std::ifstream in(p, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto cut = dir.write("cut.obj.gz", bytes.substr(0, bytes.size() / 2));
  InputError e = expect_input_error([&] { read_surface({cut}); });
  EXPECT_EQ(e.file(), cut.string());
}

// ---- ../shared/data ------------------------------------------------------------

TEST(IoReadData, DelftOutputSeparatelyFolder) {
  const auto dir = data_dir() / "real/delft_city4cfd/lod12_separate";
  TriangleSoup s = read_surface({dir});
  // One file per patch, each with its single City4CFD group name.
  EXPECT_EQ(s.patch_names,
            (std::vector<std::string>{"Buildings", "Side_0", "Side_1", "Side_2", "Side_3",
                                      "Terrain", "Top", "Vegetation", "Water"}));
  EXPECT_EQ(s.source_files.size(), 9u);
  EXPECT_EQ(s.triangles.size(), 64336u);
  EXPECT_EQ(count_patch(s, "Terrain"), 51695u);
  EXPECT_EQ(count_patch(s, "Side_0"), 6u);
  // The files share their boundary vertices by coordinate only: merged, the
  // folder has exactly the vertices of the single-file output.
  TriangleSoup one = read_surface({data_dir() / "real/delft_city4cfd/Delft_lod12.obj"});
  EXPECT_EQ(s.points.size(), one.points.size());
  EXPECT_EQ(s.origin, one.origin);
}

TEST(IoReadData, SeattleStlFolderYUp) {
  ReadOptions opt;
  opt.stl_axes = StlAxes::y_up;
  TriangleSoup s = read_surface({data_dir() / "real/seattle_city4cfd_stl"}, opt);
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"Lside", "Rside", "buildings", "ground",
                                                     "inlet", "outlet", "top"}));
  EXPECT_EQ(s.triangles.size(), 22u + 22 + 3268 + 3274 + 14 + 14 + 58);
  BoundingBox box;
  for (std::size_t i = 0; i < s.points.size(); ++i) box.add(s.user_point(i));
  EXPECT_FLOAT_EQ(box.max.z, 200.0f);  // the top, up after the y-up rotation
  EXPECT_GT(box.min.z, 11.0);          // the ground, file y ≈ 11.4
}

TEST(IoReadData, WindAroundBuildingsGz) {
  TriangleSoup s =
      read_surface({data_dir() / "real/openfoam_windAroundBuildings/buildings.obj.gz"});
  EXPECT_EQ(s.triangles.size(), 400020u);
  EXPECT_EQ(s.triangle_source.size(), 400020u);
  // 200 062 'v' lines, 27 of them repeat an earlier coordinate.
  EXPECT_EQ(s.points.size(), 200035u);
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"zone0"}));
}

}  // namespace
}  // namespace urbanvoro
