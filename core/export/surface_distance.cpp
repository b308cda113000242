#include "core/export/surface_distance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>

namespace urbanvoro {

std::vector<double> distance_to_surface(const RefinedSurface& surface,
                                        const std::vector<Vec3>& points) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Triangle = K::Triangle_3;
  using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
  std::vector<double> out(points.size(), 0.0);
  if (surface.triangles.empty()) return out;
  auto P = [](const Vec3& v) { return K::Point_3(v.x, v.y, v.z); };
  std::vector<Triangle> triangles;
  triangles.reserve(surface.triangles.size());
  for (const auto& t : surface.triangles) {
    const Triangle tri(P(surface.vertices[t[0]]), P(surface.vertices[t[1]]),
                       P(surface.vertices[t[2]]));
    if (!tri.is_degenerate()) triangles.push_back(tri);
  }
  if (triangles.empty()) return out;
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  for (std::size_t i = 0; i < points.size(); ++i)
    out[i] = std::sqrt(CGAL::to_double(tree.squared_distance(P(points[i]))));
  return out;
}

}  // namespace urbanvoro
