// Which shell lies inside which (issue 2: "several shells: fine when they nest
// properly"). A building floating in the domain box is enclosed once, so its
// normals must point into the building to point out of the fluid. One AABB
// tree per enclosing candidate, ray parity with three generic directions.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "core/domain/geometry_tests.h"

namespace urbanvoro::detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using TriangleList = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, TriangleList::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

bool inside_box(const BoundingBox& b, const Vec3& p) {
  return p.x > b.min.x && p.x < b.max.x && p.y > b.min.y && p.y < b.max.y && p.z > b.min.z &&
         p.z < b.max.z;
}

}  // namespace

std::vector<int> shell_nesting_depth(const std::vector<Vec3>& points,
                                     const std::vector<Triangle>& triangles,
                                     const std::vector<std::uint32_t>& triangle_shell,
                                     std::size_t shell_count) {
  std::vector<int> depth(shell_count, 0);
  if (shell_count < 2) return depth;
  std::vector<BoundingBox> box(shell_count);
  std::vector<Vec3> probe(shell_count);
  std::vector<bool> has_probe(shell_count, false);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const std::uint32_t s = triangle_shell[t];
    const Triangle& tr = triangles[t];
    for (int k = 0; k < 3; ++k) box[s].add(points[tr[k]]);
    if (!has_probe[s]) {
      // A face centroid: on shell s, hence strictly inside or outside any other
      // shell when shells do not intersect.
      probe[s] = (points[tr[0]] + points[tr[1]] + points[tr[2]]) / 3.0;
      has_probe[s] = true;
    }
  }
  std::vector<std::vector<std::uint32_t>> shell_faces(shell_count);
  for (std::uint32_t t = 0; t < triangles.size(); ++t) shell_faces[triangle_shell[t]].push_back(t);

  // Generic directions: a ray through an edge or vertex (which would spoil
  // the parity) needs a coincidence of measure zero; a vote of three makes
  // one such coincidence harmless.
  const K::Vector_3 dirs[3] = {
      K::Vector_3(0.5773502691896258, 0.2113248654051871, 0.7886751345948129),
      K::Vector_3(-0.3090169943749474, 0.8090169943749475, -0.5),
      K::Vector_3(0.7071067811865476, -0.6180339887498949, 0.3437)};
  for (std::size_t j = 0; j < shell_count; ++j) {
    std::vector<std::size_t> candidates;
    for (std::size_t i = 0; i < shell_count; ++i)
      if (i != j && has_probe[i] && inside_box(box[j], probe[i])) candidates.push_back(i);
    if (candidates.empty()) continue;
    TriangleList tris;
    tris.reserve(shell_faces[j].size());
    for (std::uint32_t t : shell_faces[j]) {
      const Triangle& tr = triangles[t];
      const Vec3 &a = points[tr[0]], &b = points[tr[1]], &c = points[tr[2]];
      tris.emplace_back(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z),
                        K::Point_3(c.x, c.y, c.z));
    }
    Tree tree(tris.begin(), tris.end());
    for (std::size_t i : candidates) {
      const K::Point_3 p(probe[i].x, probe[i].y, probe[i].z);
      int votes = 0;
      for (const auto& d : dirs)
        if (tree.number_of_intersected_primitives(K::Ray_3(p, d)) % 2 == 1) ++votes;
      if (votes >= 2) ++depth[i];
    }
  }
  return depth;
}

}  // namespace urbanvoro::detail
