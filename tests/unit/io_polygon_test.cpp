// Triangulation of OBJ/OFF polygons (core/io/polygon.h): convex polygons with
// vertices along straight stretches must never give a zero-area triangle
// (validation would have to drop it and open the surface), and keep their
// orientation and area.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/io/polygon.h"

namespace urbanvoro {
namespace {

TEST(IoPolygon, RandomConvexPolygonsWithStraightStretches) {
  std::uint64_t state = 99;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int trial = 0; trial < 300; ++trial) {
    // A convex k-gon (k = 3..7) in a tilted plane, each side split into
    // 1..4 pieces by extra collinear vertices.
    const int k = 3 + trial % 5;
    // Corners on a circle at sorted random angles (at least 0.05 apart).
    std::vector<double> angles;
    while (angles.size() < static_cast<std::size_t>(k)) {
      const double a = 2 * 3.14159265358979 * uniform();
      bool ok = true;
      for (double b : angles) ok &= std::fabs(a - b) > 0.05 && std::fabs(a - b) < 6.23;
      if (ok) angles.push_back(a);
    }
    std::sort(angles.begin(), angles.end());
    std::vector<Vec3> corners;
    for (double a : angles) corners.push_back({100 * std::cos(a), 100 * std::sin(a), 0});
    std::vector<Vec3> pts;
    for (int i = 0; i < k; ++i) {
      const int pieces = 1 + static_cast<int>(uniform() * 4);
      for (int j = 0; j < pieces; ++j)
        pts.push_back(corners[i] + (corners[(i + 1) % k] - corners[i]) * (double(j) / pieces));
    }
    // Tilt: rotate about x by 30 degrees and move far away (national grid).
    const double c = std::cos(0.5), s = std::sin(0.5);
    for (Vec3& q : pts) q = Vec3{q.x + 85000, c * q.y - s * q.z + 446000, s * q.y + c * q.z};
    const Vec3 normal{0, -s, c};
    std::vector<std::uint32_t> idx(pts.size());
    for (std::uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::vector<Triangle> out;
    const std::string why = io_detail::triangulate_convex_polygon(pts, idx.data(), idx.size(), out);
    ASSERT_EQ(why, "") << "trial " << trial;
    ASSERT_EQ(out.size(), pts.size() - 2);
    double area = 0, expected = 0;
    for (int i = 0; i < k; ++i)
      expected +=
          0.5 * (corners[i].x * corners[(i + 1) % k].y - corners[(i + 1) % k].x * corners[i].y);
    for (const Triangle& t : out) {
      const double a = 0.5 * dot(cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]), normal);
      EXPECT_GT(a, 1e-3) << "trial " << trial << ": degenerate or flipped triangle";
      area += a;
    }
    EXPECT_NEAR(area, expected, 1e-6 * expected) << "trial " << trial;
  }
}

TEST(IoPolygon, RefusesWhatItCannotTriangulateFaithfully) {
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {1, 1, 0}};
  std::vector<Triangle> out;
  const std::uint32_t line[] = {0, 1, 2, 3};  // all collinear
  EXPECT_NE(io_detail::triangulate_convex_polygon(pts, line, 4, out), "");
  const std::uint32_t rep[] = {0, 1, 1, 4};  // repeated vertex
  EXPECT_NE(io_detail::triangulate_convex_polygon(pts, rep, 4, out).find("repeats"),
            std::string::npos);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace urbanvoro
