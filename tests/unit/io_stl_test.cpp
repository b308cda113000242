// STL reader (issue 2): ASCII solids as patches, binary with the file stem as
// patch, binary/ASCII detection, byte offsets in errors, y-up axes.
#include <gtest/gtest.h>

#include <cstring>

#include "io_test_util.h"

namespace urbanvoro {
namespace {

using test::count_patch;
using test::data_dir;
using test::expect_input_error;

std::string facet(const Vec3& a, const Vec3& b, const Vec3& c) {
  auto v = [](const Vec3& p) {
    return "      vertex " + std::to_string(p.x) + " " + std::to_string(p.y) + " " +
           std::to_string(p.z) + "\n";
  };
  return "  facet normal 0 0 0\n    outer loop\n" + v(a) + v(b) + v(c) +
         "    endloop\n  endfacet\n";
}

// The unit tetrahedron, outward orientation, as two solids.
std::string ascii_tetra(const std::string& first_name) {
  const Vec3 o{0, 0, 0}, x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  return "solid " + first_name + "\n" + facet(o, y, x) + "endsolid " + first_name +
         "\nsolid sides\n" + facet(o, x, z) + facet(x, y, z) + facet(y, o, z) + "endsolid sides\n";
}

std::string binary_stl(const std::vector<std::array<Vec3, 3>>& tris, const char* header) {
  std::string b(80, '\0');
  std::memcpy(&b[0], header, std::min<std::size_t>(std::strlen(header), 80));
  const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
  b.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    float f[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) f[3 + 3 * k + d] = static_cast<float>(t[k][d]);
    b.append(reinterpret_cast<const char*>(f), sizeof f);
    b.append(2, '\0');
  }
  return b;
}

std::vector<std::array<Vec3, 3>> tetra_tris() {
  const Vec3 o{0, 0, 0}, x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  return {{o, y, x}, {o, x, z}, {x, y, z}, {y, o, z}};
}

TEST(IoStl, AsciiSolidsArePatchesAndVerticesAreMerged) {
  TriangleSoup s = parse_stl(ascii_tetra("bottom"), "t.stl");
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"bottom", "sides"}));
  EXPECT_EQ(s.triangle_patch, (std::vector<std::uint32_t>{0, 1, 1, 1}));
  EXPECT_EQ(s.points.size(), 4u);  // 12 corners, 4 distinct coordinates
  EXPECT_NEAR(test::signed_volume(s), 1.0 / 6.0, 1e-15);
  // Line of each `facet`.
  EXPECT_EQ(s.describe_source(0), "t.stl:2");
  EXPECT_EQ(s.describe_source(1), "t.stl:11");
}

TEST(IoStl, UpperCaseKeywordsAndByteOrderMark) {
  TriangleSoup s = parse_stl(
      "\xEF\xBB\xBFSOLID Roof\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\n"
      "VERTEX 0 1 0\nENDLOOP\nENDFACET\nENDSOLID Roof\n",
      "u.stl");
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"Roof"}));
  EXPECT_EQ(s.triangles.size(), 1u);
}

TEST(IoStl, UnnamedSolidIsNamedAfterTheFile) {
  TriangleSoup s = parse_stl(ascii_tetra(""), "some/dir/ground.stl");
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"ground", "sides"}));
}

TEST(IoStl, BinaryIsOnePatchWithByteOffsets) {
  TriangleSoup s = parse_stl(binary_stl(tetra_tris(), "exported"), "dir/wall.stl");
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"wall"}));
  EXPECT_EQ(s.triangles.size(), 4u);
  EXPECT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.triangle_source[2].byte_offset, 84u + 2 * 50u);
  EXPECT_EQ(s.triangle_source[2].line, 0u);
  EXPECT_EQ(s.describe_source(2), "dir/wall.stl@byte 184");
  EXPECT_NEAR(test::signed_volume(s), 1.0 / 6.0, 1e-7);
}

TEST(IoStl, BinaryHeaderStartingWithSolidIsStillBinary) {
  TriangleSoup s =
      parse_stl(binary_stl(tetra_tris(), "solid made by a careless exporter"), "b.stl");
  EXPECT_EQ(s.triangles.size(), 4u);
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"b"}));
  std::string b = binary_stl(tetra_tris(), "solid x\nfacet normal 0 0 1\n");
  TriangleSoup s2 = parse_stl(b, "c.stl");
  EXPECT_EQ(s2.triangles.size(), 4u);
}

TEST(IoStl, BinarySizeMismatchNamesExpectedAndActualSize) {
  std::string b = binary_stl(tetra_tris(), "x");
  b.resize(b.size() - 7);  // truncated
  InputError e = expect_input_error([&] { parse_stl(b, "cut.stl"); });
  EXPECT_EQ(e.file(), "cut.stl");
  EXPECT_EQ(e.byte_offset(), 80u);
  EXPECT_NE(e.reason().find("says 4 triangles"), std::string::npos) << e.reason();
  EXPECT_NE(e.reason().find("needs 284 bytes"), std::string::npos) << e.reason();
  EXPECT_NE(e.reason().find("has 277 bytes"), std::string::npos) << e.reason();
  EXPECT_NE(std::string(e.what()).find("cut.stl (byte 80)"), std::string::npos) << e.what();

  InputError tiny = expect_input_error([] { parse_stl(std::string(40, '\x01'), "tiny.stl"); });
  EXPECT_NE(tiny.reason().find("shorter than a binary STL header"), std::string::npos);
}

TEST(IoStl, BinaryNanNamesTheRecordOffset) {
  auto tris = tetra_tris();
  tris[3][1].y = std::numeric_limits<double>::quiet_NaN();
  InputError e = expect_input_error([&] { parse_stl(binary_stl(tris, "x"), "nan.stl"); });
  EXPECT_EQ(e.byte_offset(), 84u + 3 * 50u);
  EXPECT_NE(std::string(e.what()).find("nan.stl (byte 234)"), std::string::npos) << e.what();
}

TEST(IoStl, YUpIsRotatedToZUpKeepingOrientation) {
  // The tetrahedron with its apex along +y (y-up world).
  const Vec3 o{0, 0, 0}, x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  std::string text = "solid s\n" + facet(o, y, x) + facet(o, x, z) + facet(x, y, z) +
                     facet(y, o, z) + "endsolid s\n";
  TriangleSoup zu = parse_stl(text, "a.stl", StlAxes::z_up);
  TriangleSoup yu = parse_stl(text, "a.stl", StlAxes::y_up);
  ASSERT_EQ(yu.points.size(), 4u);
  // (x, y, z) -> (x, -z, y): the y corner goes up, the z corner to -y.
  EXPECT_EQ(yu.points[1], (Vec3{0, 0, 1}));   // was y = (0,1,0)
  EXPECT_EQ(yu.points[3], (Vec3{0, -1, 0}));  // was z = (0,0,1)
  EXPECT_NEAR(test::signed_volume(yu), test::signed_volume(zu), 1e-15);
}

TEST(IoStl, AsciiErrorsNameTheLine) {
  struct Case {
    std::string text;
    std::uint64_t line;
    const char* words;
  };
  const std::string f = facet({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  const Case cases[] = {
      {"", 1, "empty"},
      {"solid a\nendsolid a\n", 1, "without a single facet"},
      {"solid a\n" + f, 8, "missing 'endsolid'"},
      {"solid a\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 x 0\n", 5,
       "not a number"},
      {"solid a\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n"
       "    endloop\n",
       6, "2 vertices"},
      {"solid a\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 inf\n",
       5, "NaN or infinite"},
      {"solid a\n  facet normal 0 0 1\n    inner loop\n", 3, "outer loop"},
      {"solid a\n  nonsense\n", 2, "expected 'facet normal"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    InputError e = expect_input_error([&] { parse_stl(c.text, "bad.stl"); });
    EXPECT_EQ(e.file(), "bad.stl");
    EXPECT_EQ(e.line(), c.line);
    EXPECT_NE(std::string(e.what()).find("bad.stl:" + std::to_string(c.line) + ":"),
              std::string::npos)
        << e.what();
    EXPECT_NE(e.reason().find(c.words), std::string::npos) << e.reason();
  }
}

// ---- the Seattle City4CFD STLs (binary, "Rhinoceros Binary STL" header, y up)

TEST(IoStlData, SeattleBinaryFiles) {
  const auto dir = data_dir() / "real/seattle_city4cfd_stl";
  ReadOptions opt;
  opt.local_origin = false;
  TriangleSoup ground = read_surface({dir / "ground.stl"}, opt);
  EXPECT_EQ(ground.triangles.size(), 3274u);
  EXPECT_EQ(ground.points.size(), 1644u);
  EXPECT_EQ(ground.patch_names, (std::vector<std::string>{"ground"}));
  EXPECT_EQ(ground.describe_source(1), (dir / "ground.stl").string() + "@byte 134");

  opt.stl_axes = StlAxes::y_up;
  TriangleSoup top = read_surface({dir / "top.stl"}, opt);
  EXPECT_EQ(top.triangles.size(), 58u);
  BoundingBox box;
  for (const Vec3& p : top.points) box.add(p);
  // The file's y = 200 plane becomes z = 200 (up).
  EXPECT_EQ(box.min.z, 200.0);
  EXPECT_EQ(box.max.z, 200.0);
  EXPECT_FLOAT_EQ(box.min.y, -213.26536560058594f);
}

}  // namespace
}  // namespace urbanvoro
