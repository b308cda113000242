// Repair of a building that is not a closed solid by itself (issue 5,
// Delft LoD2.2 building 55: its roof ridge is written as two rims a few
// millimetres apart whose gaps cannot be filled without folding). Merging
// the points closer than a tolerance far below the data's accuracy joins
// the rims; faces that collapse to a line or a point go, and faces that end
// up on top of each other in pairs go too (they bounded the crack).
#include <algorithm>
#include <numeric>

#include "core/assemble/assemble.h"
#include "core/util/topology.h"

namespace urbanvoro {

std::size_t merge_close_points(TriangleSoup& soup, double tolerance) {
  if (!(tolerance > 0) || soup.points.empty()) return 0;
  const auto& P = soup.points;
  const std::size_t n = P.size();
  // Sweep along x: only points within `tolerance` in x can be that close.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return P[a].x != P[b].x ? P[a].x < P[b].x : a < b;
  });
  UnionFind uf(n);
  const double t2 = tolerance * tolerance;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n && P[order[j]].x - P[order[i]].x < tolerance; ++j)
      if (squared_distance(P[order[i]], P[order[j]]) < t2) uf.unite(order[i], order[j]);
  // Each group moves onto its lowest-numbered point (the others' exact
  // coordinates are kept, not an average that would move them all).
  std::vector<std::uint32_t> rep(n, UINT32_MAX);
  std::size_t merged = 0;
  for (std::uint32_t v = 0; v < n; ++v) {
    const auto r = uf.find(v);
    if (rep[r] == UINT32_MAX)
      rep[r] = v;
    else
      ++merged;
  }
  if (merged == 0) return 0;
  for (auto& t : soup.triangles)
    for (auto& v : t) v = rep[uf.find(v)];
  soup.remove_triangles_if([&](std::size_t f) {
    const auto& t = soup.triangles[f];
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
  });
  // Faces now on the same three points: one crack rim on the other.
  AssembleReport ignored;
  std::vector<char> none(soup.patch_names.size(), 0);
  soup = remove_coincident_faces(std::move(soup), none, ignored);
  return merged;
}

}  // namespace urbanvoro
