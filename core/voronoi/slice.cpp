#include "core/voronoi/slice.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "core/util/topology.h"

namespace urbanvoro {

double MeshSlice::area(std::size_t i) const {
  Vec3 n{0, 0, 0};
  const std::uint32_t b = offsets[i], e = offsets[i + 1];
  for (std::uint32_t k = b; k < e; ++k) n += cross(points[k], points[k + 1 < e ? k + 1 : b]);
  return 0.5 * length(n);
}

MeshSlice slice_mesh(const PolyMesh& mesh, const SlicePlane& plane) {
  MeshSlice out;
  const Vec3 unit = normalized(plane.normal);
  const std::size_t np = mesh.points.size();
  // Only signs and ratios of these are used: no normalisation, so a point
  // that lies on the plane as given (integer data, say) gets exactly 0.
  std::vector<double> s(np);
  for (std::size_t p = 0; p < np; ++p) s[p] = dot(plane.normal, mesh.points[p]) - plane.offset;
  auto above = [&](std::uint32_t p) { return s[p] >= 0; };

  // One segment per crossing face and side: the face's two cut edges (keys)
  // as seen by one of its cells.
  struct Segment {
    std::uint32_t cell;
    std::uint64_t a, b;
  };
  std::vector<Segment> segments;
  std::unordered_map<std::uint64_t, Vec3> cut_point;  // per cut edge
  std::vector<std::pair<double, std::uint64_t>> crossings;
  const std::size_t nf = mesh.face_count();
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
    if (e - b < 3) continue;
    bool any_above = false, any_below = false;
    for (std::uint32_t k = b; k < e; ++k)
      (above(mesh.face_points[k]) ? any_above : any_below) = true;
    if (!any_above || !any_below) continue;
    crossings.clear();
    Vec3 face_normal{0, 0, 0};
    for (std::uint32_t k = b; k < e; ++k)
      face_normal += cross(mesh.points[mesh.face_points[k]],
                           mesh.points[mesh.face_points[k + 1 < e ? k + 1 : b]]);
    // Crossings lie on the line plane ∩ face plane; sorted along it they pair
    // up inside the face (two for a convex face, more for a non-convex one).
    const Vec3 along = cross(unit, face_normal);
    for (std::uint32_t k = b; k < e; ++k) {
      const std::uint32_t p = mesh.face_points[k], q = mesh.face_points[k + 1 < e ? k + 1 : b];
      if (above(p) == above(q)) continue;
      const std::uint64_t key = edge_key(p, q);
      auto it = cut_point.find(key);
      if (it == cut_point.end()) {
        // Interpolate from the lower index so both faces of the edge get the same point.
        const std::uint32_t lo = std::min(p, q), hi = std::max(p, q);
        const double t = s[lo] / (s[lo] - s[hi]);
        it =
            cut_point.emplace(key, mesh.points[lo] + (mesh.points[hi] - mesh.points[lo]) * t).first;
      }
      crossings.emplace_back(dot(it->second, along), key);
    }
    std::sort(crossings.begin(), crossings.end());
    for (std::size_t c = 0; c + 1 < crossings.size(); c += 2) {
      segments.push_back({static_cast<std::uint32_t>(mesh.owner[f]), crossings[c].second,
                          crossings[c + 1].second});
      if (f < mesh.internal_face_count())
        segments.push_back({static_cast<std::uint32_t>(mesh.neighbour[f]), crossings[c].second,
                            crossings[c + 1].second});
    }
  }
  std::stable_sort(segments.begin(), segments.end(),
                   [](const Segment& x, const Segment& y) { return x.cell < y.cell; });

  // Chain each cell's segments into loops through their shared cut edges.
  std::unordered_map<std::uint64_t, std::array<std::uint32_t, 2>> at;  // cut edge -> segments
  std::vector<std::uint8_t> used;
  for (std::size_t i = 0; i < segments.size();) {
    std::size_t j = i;
    while (j < segments.size() && segments[j].cell == segments[i].cell) ++j;
    at.clear();
    const std::uint32_t none = ~0u;
    for (std::size_t k = i; k < j; ++k)
      for (std::uint64_t key : {segments[k].a, segments[k].b}) {
        auto& slot = at.try_emplace(key, std::array<std::uint32_t, 2>{none, none}).first->second;
        slot[slot[0] == none ? 0 : 1] = static_cast<std::uint32_t>(k - i);
      }
    used.assign(j - i, 0);
    for (std::size_t start = 0; start < j - i; ++start) {
      if (used[start]) continue;
      const std::size_t first_point = out.points.size();
      std::size_t seg = start;
      std::uint64_t key = segments[i + seg].a;
      bool closed = false;
      for (std::size_t guard = 0; guard <= j - i; ++guard) {
        used[seg] = 1;
        out.points.push_back(cut_point.at(key));
        const Segment& sg = segments[i + seg];
        key = sg.a == key ? sg.b : sg.a;
        const auto& slot = at.at(key);
        const std::uint32_t next = slot[0] == seg ? slot[1] : slot[0];
        if (next == none) break;  // an open cell: drop the loop
        if (next == start) {
          closed = true;
          break;
        }
        if (used[next]) break;
        seg = next;
      }
      // Counter-clockwise seen from the normal's side.
      Vec3 n{0, 0, 0};
      double perimeter = 0;
      for (std::size_t k = first_point; k < out.points.size(); ++k) {
        const Vec3& p = out.points[k];
        const Vec3& q = out.points[k + 1 < out.points.size() ? k + 1 : first_point];
        n += cross(p - out.points[first_point], q - out.points[first_point]);
        perimeter += distance(p, q);
      }
      // A cell that only touches the plane (a vertex or an edge on it, the rest
      // below) leaves a loop of coincident points: a touch, not a section.
      if (!closed || out.points.size() - first_point < 3 ||
          !(0.5 * length(n) > 1e-12 * perimeter * perimeter)) {
        out.points.resize(first_point);
        continue;
      }
      if (dot(n, unit) < 0)
        std::reverse(out.points.begin() + static_cast<long>(first_point), out.points.end());
      out.cell.push_back(segments[i].cell);
      out.offsets.push_back(static_cast<std::uint32_t>(out.points.size()));
    }
    i = j;
  }
  return out;
}

}  // namespace urbanvoro
