// OFF reader (issue 2): single patch named after the file; errors name the line.
#include <gtest/gtest.h>

#include "io_test_util.h"

namespace urbanvoro {
namespace {

using test::data_dir;
using test::expect_input_error;

TEST(IoOff, ReadsTrianglesAndPolygonsIntoOnePatchNamedAfterTheFile) {
  TriangleSoup s = parse_off(
      "OFF\n# a unit square pyramid\n5 5 0\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n"
      "4 0 3 2 1\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4 255 0 0\n",
      "dir/pyramid.off");
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"pyramid"}));
  EXPECT_EQ(s.points.size(), 5u);
  ASSERT_EQ(s.triangles.size(), 6u);  // the square base gives two
  EXPECT_EQ(s.describe_source(0), "dir/pyramid.off:9");
  EXPECT_EQ(s.describe_source(1), "dir/pyramid.off:9");
  EXPECT_EQ(s.describe_source(5), "dir/pyramid.off:13");
  EXPECT_NEAR(test::signed_volume(s), 1.0 / 3.0, 1e-15);
}

TEST(IoOff, CountsOnTheHeaderLineAndColouredVariants) {
  TriangleSoup s =
      parse_off("COFF 3 1 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n3 0 1 2\n", "c.off");
  EXPECT_EQ(s.triangles.size(), 1u);
}

TEST(IoOff, ErrorsNameFileAndLine) {
  struct Case {
    const char* text;
    std::uint64_t line;
    const char* words;
  };
  const Case cases[] = {
      {"", 1, "empty"},
      {"PLY\n3 1 0\n", 1, "not an OFF file"},
      {"OFF\n3 x 0\n", 2, "face count"},
      {"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", 2, "no faces"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n", 4, "2 of 3 vertices"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n", 5, "0 of 1 faces"},
      {"OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n", 4, "NaN or infinite"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", 6, "out of range"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", 6, "out of range"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", 6, "needs at least 3"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", 6, "2 of its 3"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n99999999999 0 1\n", 6, "too short"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    InputError e = expect_input_error([&] { parse_off(c.text, "bad.off"); });
    EXPECT_EQ(e.file(), "bad.off");
    EXPECT_EQ(e.line(), c.line);
    EXPECT_NE(std::string(e.what()).find("bad.off:" + std::to_string(c.line) + ":"),
              std::string::npos)
        << e.what();
    EXPECT_NE(e.reason().find(c.words), std::string::npos) << e.reason();
  }
}

TEST(IoOffData, CgalMeshes) {
  TriangleSoup cube = read_surface({data_dir() / "plc/cube.off"});
  EXPECT_EQ(cube.triangles.size(), 12u);
  EXPECT_EQ(cube.points.size(), 8u);
  EXPECT_EQ(cube.patch_names, (std::vector<std::string>{"cube"}));
  // cube.off spans [-1, 1]^3: it contains 0, so no local origin is needed.
  EXPECT_EQ(cube.origin, (Vec3{0, 0, 0}));
  EXPECT_NEAR(std::abs(test::signed_volume(cube)), 8.0, 1e-12);

  // Comments before the header (CGAL's "#CBP" block).
  TriangleSoup sphere = read_surface({data_dir() / "plc/sphere966.off"});
  EXPECT_EQ(sphere.triangles.size(), 1848u);
  EXPECT_EQ(sphere.points.size(), 926u);

  TriangleSoup fandisk = read_surface({data_dir() / "plc/fandisk.off"});
  EXPECT_EQ(fandisk.triangles.size(), 12946u);
  EXPECT_EQ(fandisk.points.size(), 6475u);
}

}  // namespace
}  // namespace urbanvoro
