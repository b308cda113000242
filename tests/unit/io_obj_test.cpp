// OBJ reader (issue 2, "Reading a PLC"): City4CFD groups, index forms,
// polygons, and every error naming file:line.
#include <gtest/gtest.h>

#include <cmath>

#include "io_test_util.h"

namespace urbanvoro {
namespace {

using test::count_patch;
using test::data_dir;
using test::expect_input_error;

const char* kTetra =
    "# a tetrahedron\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 0 1 0\n"
    "v 0 0 1\n"
    "g Bottom\n"
    "f 1 3 2\n"
    "g Sides\n"
    "f 1 2 4\n"
    "f 2 3 4\n"
    "f 3 1 4\n";

TEST(IoObj, ReadsGroupsAsPatchesWithSourceLines) {
  TriangleSoup s = parse_obj(kTetra, "tet.obj");
  ASSERT_EQ(s.points.size(), 4u);
  ASSERT_EQ(s.triangles.size(), 4u);
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"Bottom", "Sides"}));
  EXPECT_EQ(s.triangle_patch, (std::vector<std::uint32_t>{0, 1, 1, 1}));
  EXPECT_EQ(s.triangles[0], (Triangle{0, 2, 1}));
  EXPECT_EQ(s.describe_source(0), "tet.obj:7");
  EXPECT_EQ(s.describe_source(3), "tet.obj:11");
  EXPECT_NEAR(test::signed_volume(s), 1.0 / 6.0, 1e-15);
}

TEST(IoObj, IndexFormsAndNegativeIndices) {
  TriangleSoup s = parse_obj(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3/1/1\n"
      "f 1//1 2//1 3//1\n"
      "f 1/1 2/1 3/1\n"
      "f -3 -2 -1\n"
      "f -3/1/1 -2//1 -1/1\n",
      "forms.obj");
  ASSERT_EQ(s.triangles.size(), 5u);
  for (const Triangle& t : s.triangles) EXPECT_EQ(t, (Triangle{0, 1, 2}));
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"default"}));
}

TEST(IoObj, RelativeIndicesCountVerticesAboveTheLine) {
  TriangleSoup s =
      parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -3 -1\n", "rel.obj");
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(s.triangles[1], (Triangle{0, 1, 3}));
}

TEST(IoObj, FacesBeforeAnyGroupGoToDefault) {
  TriangleSoup s =
      parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\ng Top\nf 1 2 4\n", "d.obj");
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"default", "Top"}));
  EXPECT_EQ(s.triangle_patch, (std::vector<std::uint32_t>{0, 1}));
}

TEST(IoObj, FallsBackToObjectThenMaterial) {
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
  TriangleSoup o =
      parse_obj(verts + "o A\nusemtl red\nf 1 2 3\no B\nusemtl red\nf 1 2 4\n", "o.obj");
  EXPECT_EQ(o.patch_names, (std::vector<std::string>{"A", "B"}));
  TriangleSoup m = parse_obj(verts + "usemtl red\nf 1 2 3\nusemtl blue\nf 1 2 4\n", "m.obj");
  EXPECT_EQ(m.patch_names, (std::vector<std::string>{"red", "blue"}));
  // With groups present, objects and materials are ignored.
  TriangleSoup g = parse_obj(verts + "o A\ng G1\nusemtl red\nf 1 2 3\no B\nf 1 2 4\n", "g.obj");
  EXPECT_EQ(g.patch_names, (std::vector<std::string>{"G1"}));
}

TEST(IoObj, RepeatedGroupNamesJoinOnePatch) {
  TriangleSoup s = parse_obj(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng A\nf 1 2 3\ng B\nf 1 2 4\ng A\nf 2 3 4\n", "r.obj");
  EXPECT_EQ(s.patch_names.size(), 2u);
  EXPECT_EQ(s.triangle_patch, (std::vector<std::uint32_t>{0, 1, 0}));
}

TEST(IoObj, IgnoresTexturesNormalsSmoothingLinesAndComments) {
  TriangleSoup s = parse_obj(
      "mtllib a.mtl\n# c\n\nv 0 0 0 1\nv 1 0 0\r\nv 0 1 0 0.5 0.5 0.5\nvt 0 1\nvn 0 0 1\n"
      "s off\nl 1 2\nf 1 2 3 # trailing\n",
      "ign.obj");
  EXPECT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.points[2], (Vec3{0, 1, 0}));
}

TEST(IoObj, ConvexPlanarPolygonsAreTriangulated) {
  // A square with a vertex in the middle of one side (a T-junction a
  // neighbour might share): 3 triangles, none degenerate, same orientation.
  TriangleSoup s =
      parse_obj("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nf 1 2 3 4 5\n", "quad.obj");
  ASSERT_EQ(s.triangles.size(), 3u);
  double area = 0;
  for (const Triangle& t : s.triangles) {
    const Vec3 n = cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]);
    EXPECT_GT(n.z, 1e-12) << "degenerate or flipped triangle";
    area += 0.5 * n.z;
    EXPECT_EQ(s.describe_source(&t - s.triangles.data()), "quad.obj:6");
  }
  EXPECT_DOUBLE_EQ(area, 4.0);
}

TEST(IoObj, PolygonWithStraightStretchesOnEverySideHasNoDegenerateTriangle) {
  // A triangle with 4 extra vertices along each side: no fan works here.
  std::string text;
  std::string face = "f";
  const double corner[3][2] = {{0, 0}, {4, 0}, {0, 4}};
  int id = 0;
  for (int e = 0; e < 3; ++e)
    for (int i = 0; i < 5; ++i) {
      const double t = i / 5.0;
      const double x = corner[e][0] + t * (corner[(e + 1) % 3][0] - corner[e][0]);
      const double y = corner[e][1] + t * (corner[(e + 1) % 3][1] - corner[e][1]);
      text += "v " + std::to_string(x) + " " + std::to_string(y) + " 0\n";
      face += " " + std::to_string(++id);
    }
  TriangleSoup s = parse_obj(text + face + "\n", "tri15.obj");
  ASSERT_EQ(s.triangles.size(), 13u);
  double area = 0;
  for (const Triangle& t : s.triangles) {
    const Vec3 n = cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]);
    EXPECT_GT(n.z, 1e-6) << "degenerate or flipped triangle";
    area += 0.5 * n.z;
  }
  EXPECT_NEAR(area, 8.0, 1e-12);
}

TEST(IoObj, NonConvexOrNonPlanarPolygonsAreErrorsNamingTheLine) {
  auto e = expect_input_error([] {
    parse_obj("v 0 0 0\nv 2 0 0\nv 1 0.2 0\nv 2 2 0\nv 0 2 0\nf 1 2 3 4 5\n", "concave.obj");
  });
  EXPECT_EQ(e.file(), "concave.obj");
  EXPECT_EQ(e.line(), 6u);
  EXPECT_NE(std::string(e.what()).find("concave.obj:6"), std::string::npos);
  EXPECT_NE(e.reason().find("not convex"), std::string::npos);

  e = expect_input_error(
      [] { parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0.5\nv 0 1 0\n\nf 1 2 3 4\n", "bent.obj"); });
  EXPECT_EQ(e.line(), 6u);
  EXPECT_NE(e.reason().find("not planar"), std::string::npos);

  // A pentagram turns the same way at every corner but is not convex.
  std::string star;
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * 3.14159265358979 * (2 * k) / 5;
    star += "v " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 0\n";
  }
  e = expect_input_error([&] { parse_obj(star + "f 1 2 3 4 5\n", "star.obj"); });
  EXPECT_EQ(e.line(), 6u);
}

TEST(IoObj, ErrorsNameFileAndLine) {
  struct Case {
    const char* text;
    std::uint64_t line;
    const char* words;
  };
  const Case cases[] = {
      {"", 1, "empty"},
      {"  \n\n", 1, "empty"},
      {"hello world\n", 1, "not an OBJ"},
      {"# only a comment\n", 1, "no 'v' or 'f'"},
      {"v 0 0 0\nv 1 0 0\n", 2, "no faces"},
      {"v 0 0 0\nv 1 0 x\n", 2, "not a number"},
      {"v 0 0 0\nv 1 0\n", 2, "2 coordinates"},
      {"v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", 2, "NaN or infinite"},
      {"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n", 2, "NaN or infinite"},
      {"v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n", 2, "out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "index 0"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n", 5, "out of range"},
      {"v 0 0 0\nv 1 0 0\nf 1 2 -3\nv 0 1 0\n", 3, "out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", 4, "needs at least 3"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a\n", 4, "not a vertex index"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nbogus 1\n", 5, "unknown OBJ statement"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    InputError e = expect_input_error([&] { parse_obj(c.text, "bad.obj"); });
    EXPECT_EQ(e.file(), "bad.obj");
    EXPECT_EQ(e.line(), c.line);
    EXPECT_NE(std::string(e.what()).find("bad.obj:" + std::to_string(c.line) + ":"),
              std::string::npos)
        << e.what();
    EXPECT_NE(e.reason().find(c.words), std::string::npos) << e.reason();
  }
}

TEST(IoObj, ByteOrderMarkAndCommentsAfterGroupNames) {
  TriangleSoup s = parse_obj(
      "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\ng Terrain   # ground\nf 1 2 3\n", "bom.obj");
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"Terrain"}));
}

TEST(IoObj, ForwardReferencesAreAllowed) {
  TriangleSoup s = parse_obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "fwd.obj");
  EXPECT_EQ(s.triangles.size(), 1u);
}

TEST(IoObj, DuplicateCoordinatesAreMerged) {
  TriangleSoup s = parse_obj(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv -0 1 0\nv 0 0 1\nf 1 2 3\nf 4 5 6\n", "dup.obj");
  EXPECT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.triangles[1], (Triangle{1, 2, 3}));
}

// ---- City4CFD files from ../shared/data ------------------------------------

TEST(IoObjData, SingleBuildingGroups) {
  TriangleSoup s = read_surface({data_dir() / "city4cfd/single_building.obj"});
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"Terrain", "Buildings", "Top", "Side_1",
                                                     "Back", "Side_2", "Front"}));
  EXPECT_EQ(s.triangles.size(), 316u);
  EXPECT_EQ(s.points.size(), 160u);
  EXPECT_EQ(count_patch(s, "Terrain"), 116u);
  EXPECT_EQ(count_patch(s, "Buildings"), 16u);
  EXPECT_EQ(count_patch(s, "Top"), 120u);
  EXPECT_EQ(count_patch(s, "Front"), 12u);
  // Line 162 is the first face after "g Terrain" on line 161.
  EXPECT_EQ(s.describe_source(0), (data_dir() / "city4cfd/single_building.obj").string() + ":162");
}

TEST(IoObjData, BoxBuildingReusesEarlierVertexBlocks) {
  // City4CFD writes each group's new vertices before its g line; "Buildings"
  // faces use terrain vertices (5, 7, 15, 17) and its own (37..40).
  TriangleSoup s = read_surface({data_dir() / "city4cfd/box_building_water.obj"});
  EXPECT_EQ(s.triangles.size(), 84u);
  EXPECT_EQ(s.patch_names, (std::vector<std::string>{"Terrain", "Buildings", "Side_1", "Back",
                                                     "Side_2", "Front", "Top", "Water"}));
  EXPECT_EQ(count_patch(s, "Water"), 6u);
  const std::size_t first_building = count_patch(s, "Terrain");
  ASSERT_EQ(s.patch_names[s.triangle_patch[first_building]], "Buildings");
  const Triangle t = s.triangles[first_building];  // "f 5 37 15"
  EXPECT_EQ(s.user_point(t[0]), (Vec3{-5, -5, 0}));
  EXPECT_EQ(s.user_point(t[1]), (Vec3{5, -5, 10}));
}

TEST(IoObjData, DelftLod12) {
  TriangleSoup s = read_surface({data_dir() / "real/delft_city4cfd/Delft_lod12.obj"});
  EXPECT_EQ(s.triangles.size(), 64336u);
  EXPECT_EQ(s.patch_names,
            (std::vector<std::string>{"Terrain", "Buildings", "Side_0", "Side_1", "Side_2",
                                      "Side_3", "Top", "Vegetation", "Water"}));
  EXPECT_EQ(count_patch(s, "Terrain"), 51695u);
  EXPECT_EQ(count_patch(s, "Buildings"), 7276u);
  EXPECT_EQ(count_patch(s, "Water"), 450u);
  EXPECT_EQ(s.triangle_source.size(), s.triangles.size());
}

}  // namespace
}  // namespace urbanvoro
