// Distance to the refined surface, as shown per cell in mesh.vtu.
#include <gtest/gtest.h>

#include "core/export/surface_distance.h"

using namespace urbanvoro;

TEST(ExportSurfaceDistance, DistancesToATwoTriangleSquare) {
  RefinedSurface s;
  s.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  s.triangle_patch = {0, 0};
  s.patch_names = {"Terrain"};
  const auto d =
      distance_to_surface(s, {{0.5, 0.5, 2}, {0.25, 0.75, -0.5}, {2, 0.5, 0}, {2, 2, 1}});
  ASSERT_EQ(d.size(), 4u);
  EXPECT_NEAR(d[0], 2.0, 1e-15);
  EXPECT_NEAR(d[1], 0.5, 1e-15);
  EXPECT_NEAR(d[2], 1.0, 1e-15);
  EXPECT_NEAR(d[3], std::sqrt(3.0), 1e-15);
}
