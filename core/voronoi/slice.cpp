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

namespace {

/// The cut of the faces `faces` (ascending; null: every face) — all the
/// faces the plane may cross, so the result is the whole slice.
MeshSlice slice_faces(const PolyMesh& mesh, const SlicePlane& plane,
                      const std::vector<std::uint32_t>* faces) {
  MeshSlice out;
  const Vec3 unit = normalized(plane.normal);
  // Only signs and ratios of these are used: no normalisation, so a point
  // that lies on the plane as given (integer data, say) gets exactly 0.
  // Computed where needed rather than for every point: a slice through a
  // large mesh touches few of them (SliceIndex).
  auto side = [&](std::uint32_t p) { return dot(plane.normal, mesh.points[p]) - plane.offset; };
  auto above = [&](std::uint32_t p) { return side(p) >= 0; };

  // One segment per crossing face and side: the face's two cut edges (keys)
  // as seen by one of its cells.
  struct Segment {
    std::uint32_t cell;
    std::uint64_t a, b;
  };
  std::vector<Segment> segments;
  std::unordered_map<std::uint64_t, Vec3> cut_point;  // per cut edge
  std::vector<std::pair<double, std::uint64_t>> crossings;
  const std::size_t nf = faces ? faces->size() : mesh.face_count();
  for (std::size_t fi = 0; fi < nf; ++fi) {
    const std::size_t f = faces ? (*faces)[fi] : fi;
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
        const double slo = side(lo), shi = side(hi);
        const double t = slo / (slo - shi);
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

}  // namespace

MeshSlice slice_mesh(const PolyMesh& mesh, const SlicePlane& plane) {
  return slice_faces(mesh, plane, nullptr);
}

// --- SliceIndex: a bounding-volume hierarchy over the faces -----------------

namespace {
constexpr std::uint32_t kLeafFaces = 16;
}

namespace {
// Plain comparisons: std::fmin/fmax are library calls here, and NaN cannot
// occur (mesh points are finite).
void grow(BoundingBox& b, const Vec3& p) {
  b.min = {p.x < b.min.x ? p.x : b.min.x, p.y < b.min.y ? p.y : b.min.y,
           p.z < b.min.z ? p.z : b.min.z};
  b.max = {p.x > b.max.x ? p.x : b.max.x, p.y > b.max.y ? p.y : b.max.y,
           p.z > b.max.z ? p.z : b.max.z};
}
void grow(BoundingBox& b, const BoundingBox& c) {
  if (c.empty()) return;
  grow(b, c.min);
  grow(b, c.max);
}
}  // namespace

namespace {
// Spreads the low 21 bits of v to every third bit (Morton code).
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

SliceIndex::SliceIndex(const PolyMesh& mesh) : mesh_(&mesh) {
  const std::size_t nf = mesh.face_count();
  if (nf == 0) return;
  // A linear bounding-volume hierarchy: faces sorted along a Morton curve of
  // their first point (neighbouring faces end up together), leaves of
  // kLeafFaces consecutive faces, parents over pairs of consecutive nodes.
  // One sort and linear passes: the GUI builds it with every mesh.
  BoundingBox all;
  for (const Vec3& p : mesh.points) grow(all, p);
  const Vec3 ext = all.max - all.min;
  const double scale = 2097151.0 / std::max({ext.x, ext.y, ext.z, 1e-300});
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    std::uint64_t code = 0;
    if (mesh.face_offsets[f + 1] > mesh.face_offsets[f]) {
      const Vec3 q = (mesh.points[mesh.face_points[mesh.face_offsets[f]]] - all.min) * scale;
      code = spread3(static_cast<std::uint64_t>(q.x)) |
             spread3(static_cast<std::uint64_t>(q.y)) << 1 |
             spread3(static_cast<std::uint64_t>(q.z)) << 2;
    }
    order[f] = {code, static_cast<std::uint32_t>(f)};
  }
  std::sort(order.begin(), order.end());  // (code, face id): deterministic
  faces_.resize(nf);
  for (std::size_t i = 0; i < nf; ++i) faces_[i] = order[i].second;
  order = {};

  for (std::uint32_t b = 0; b < nf; b += kLeafFaces) {
    Node leaf;
    leaf.begin = b;
    leaf.end = static_cast<std::uint32_t>(std::min<std::size_t>(nf, b + kLeafFaces));
    for (std::uint32_t i = leaf.begin; i < leaf.end; ++i) {
      const std::uint32_t f = faces_[i];
      for (std::uint32_t k = mesh.face_offsets[f]; k < mesh.face_offsets[f + 1]; ++k)
        grow(leaf.box, mesh.points[mesh.face_points[k]]);
    }
    nodes_.push_back(leaf);
  }
  // Levels upwards; an odd node out is carried up unchanged.
  std::size_t level_begin = 0, level_end = nodes_.size();
  while (level_end - level_begin > 1) {
    for (std::size_t a = level_begin; a < level_end; a += 2) {
      if (a + 1 == level_end) {
        nodes_.push_back(nodes_[a]);
        continue;
      }
      Node parent;
      parent.left = static_cast<std::uint32_t>(a);
      parent.begin = nodes_[a].begin;
      parent.end = nodes_[a + 1].end;
      grow(parent.box, nodes_[a].box);
      grow(parent.box, nodes_[a + 1].box);
      nodes_.push_back(parent);
    }
    level_begin = level_end;
    level_end = nodes_.size();
  }
  root_ = static_cast<std::uint32_t>(nodes_.size() - 1);
}

MeshSlice SliceIndex::slice(const SlicePlane& plane) const {
  std::vector<std::uint32_t> candidates;
  if (!nodes_.empty()) {
    std::vector<std::uint32_t> stack{root_};
    const Vec3& n = plane.normal;
    while (!stack.empty()) {
      const Node& node = nodes_[stack.back()];
      stack.pop_back();
      if (node.box.empty()) continue;
      // Range of dot(n, x) − offset over the box, widened by a relative
      // margin so rounding never drops a face the exact per-point test
      // would cut (the test in slice_faces decides).
      const Vec3 c = node.box.center(), h = (node.box.max - node.box.min) * 0.5;
      const double d = dot(n, c) - plane.offset;
      const double r = std::abs(n.x) * h.x + std::abs(n.y) * h.y + std::abs(n.z) * h.z;
      const double margin = 1e-9 * (std::abs(dot(n, c)) + r + std::abs(plane.offset)) + 1e-300;
      if (d + r + margin < 0 || d - r - margin > 0) continue;
      if (node.leaf()) {
        candidates.insert(candidates.end(), faces_.begin() + node.begin, faces_.begin() + node.end);
      } else {
        stack.push_back(node.left + 1);
        stack.push_back(node.left);
      }
    }
  }
  // Ascending face order: the same polygons in the same order as slice_mesh.
  std::sort(candidates.begin(), candidates.end());
  last_candidates_.store(candidates.size(), std::memory_order_relaxed);
  return slice_faces(*mesh_, plane, &candidates);
}

}  // namespace urbanvoro
