// `assemble` (issue 5): exact coincidences first, then per-building
// diagnosis of what still keeps the domain from being valid. Topology only:
// no point moves here, so the geometry of every patch is the input's.
// Sorted key arrays and union-find keep it O(n log n); the face-pair
// intersection sweep is validation's (core/domain/self_intersections.cpp).
#include "core/assemble/assemble.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <unordered_map>

#include "core/assemble/boolean.h"
#include "core/domain/geometry_tests.h"
#include "core/io/read.h"
#include "core/util/deterministic_heap.h"
#include "core/util/topology.h"

namespace urbanvoro {
namespace {

bool starts_with_ci(const std::string& s, const std::string& prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) !=
        std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  return true;
}

bool repeated(const Triangle& t) {
  return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}
bool positive_cycle(const Triangle& t) {
  return ((t[0] > t[1]) + (t[0] > t[2]) + (t[1] > t[2])) % 2 == 0;
}

/// Edge -> faces, as (key, face) pairs sorted by key.
std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted_edges(
    const std::vector<Triangle>& tris, const std::vector<char>* include = nullptr) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> e;
  e.reserve(3 * tris.size());
  for (std::uint32_t t = 0; t < tris.size(); ++t) {
    if (include && !(*include)[t]) continue;
    for (int k = 0; k < 3; ++k) e.emplace_back(edge_key(tris[t][k], tris[t][(k + 1) % 3]), t);
  }
  std::sort(e.begin(), e.end());
  return e;
}

/// Step 1 with the kept faces' input indices.
TriangleSoup remove_coincident(TriangleSoup soup, const std::vector<char>& is_building_patch,
                               AssembleReport& report, std::vector<std::uint32_t>& kept_index) {
  // Count vertices merged by coordinate (the readers merge within a file; a
  // soup built in code or from several files may still repeat coordinates).
  std::vector<std::uint32_t> order(soup.points.size());
  std::iota(order.begin(), order.end(), 0u);
  const auto& P = soup.points;
  auto less = [&](std::uint32_t a, std::uint32_t b) {
    if (P[a].x != P[b].x) return P[a].x < P[b].x;
    if (P[a].y != P[b].y) return P[a].y < P[b].y;
    if (P[a].z != P[b].z) return P[a].z < P[b].z;
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> rep(P.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j < order.size() && P[order[j]] == P[order[i]]) ++j;
    for (std::size_t k = i; k < j; ++k) rep[order[k]] = order[i];
    report.points_merged += j - i - 1;
    i = j;
  }
  for (Triangle& tr : soup.triangles)
    for (auto& v : tr) v = rep[v];

  const std::size_t n = soup.triangles.size();
  struct Key {
    Triangle v;
    std::uint32_t t;
  };
  std::vector<Key> keys;
  keys.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    Key k{soup.triangles[t], t};
    std::sort(k.v.begin(), k.v.end());
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end(),
            [](const Key& a, const Key& b) { return a.v != b.v ? a.v < b.v : a.t < b.t; });
  std::vector<char> removed(n, 0);
  auto patch_of = [&](std::uint32_t t) { return soup.triangle_patch[t]; };
  auto building = [&](std::uint32_t t) {
    const auto p = patch_of(t);
    return p < is_building_patch.size() && is_building_patch[p];
  };
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j].v == keys[i].v) ++j;
    if (j - i > 1 && !repeated(keys[i].v)) {
      // Identical copies (same patch and orientation) are one face written
      // twice: keep one. What remains are distinct surfaces lying on each
      // other (a building bottom on the terrain, the two sides of a partition
      // wall): removing them in pairs glues the surfaces along the pair's
      // edges, which is what the modeller meant.
      std::vector<std::uint32_t> group;
      for (std::size_t k = i; k < j; ++k) {
        const std::uint32_t t = keys[k].t;
        bool copy = false;
        for (std::uint32_t q : group)
          if (patch_of(q) == patch_of(t) &&
              positive_cycle(soup.triangles[q]) == positive_cycle(soup.triangles[t])) {
            copy = true;
            break;
          }
        if (copy) {
          removed[t] = 1;
          ++report.identical_copies_removed;
        } else {
          group.push_back(t);
        }
      }
      // Pair building faces with non-building faces first (bottom on
      // terrain), then what is left among themselves (partition walls).
      std::vector<std::uint32_t> b, o;
      for (std::uint32_t t : group) (building(t) ? b : o).push_back(t);
      while (!b.empty() && !o.empty()) {
        removed[b.back()] = removed[o.back()] = 1;
        b.pop_back();
        o.pop_back();
        ++report.coincident_pairs_removed;
        ++report.coincident_building_terrain;
      }
      for (auto* rest : {&b, &o})
        while (rest->size() >= 2) {
          removed[rest->back()] = 1;
          rest->pop_back();
          removed[rest->back()] = 1;
          rest->pop_back();
          ++report.coincident_pairs_removed;
          if (rest == &b) ++report.coincident_building_building;
        }
    }
    i = j;
  }
  TriangleSoup out;
  out.origin = soup.origin;
  out.patch_names = soup.patch_names;
  out.source_files = soup.source_files;
  const bool have_source = soup.triangle_source.size() == n;
  std::vector<std::uint32_t> new_index(soup.points.size(), UINT32_MAX);
  kept_index.clear();
  for (std::uint32_t t = 0; t < n; ++t) {
    if (removed[t]) continue;
    Triangle tr = soup.triangles[t];
    for (auto& v : tr) {
      if (new_index[v] == UINT32_MAX) {
        new_index[v] = static_cast<std::uint32_t>(out.points.size());
        out.points.push_back(soup.points[v]);
      }
      v = new_index[v];
    }
    out.triangles.push_back(tr);
    out.triangle_patch.push_back(soup.triangle_patch[t]);
    if (have_source) out.triangle_source.push_back(soup.triangle_source[t]);
    kept_index.push_back(t);
  }
  return out;
}

/// Buildings as read: building faces connected through edges that exactly
/// two building faces share (a wall line shared by touching buildings is
/// used by four and separates them). Returns per-face building id or
/// UINT32_MAX for non-building faces; ids in order of first face.
std::vector<std::uint32_t> building_shells(const TriangleSoup& soup,
                                           const std::vector<char>& is_building_patch,
                                           std::size_t& count) {
  const std::size_t n = soup.triangles.size();
  std::vector<char> bface(n, 0);
  for (std::size_t t = 0; t < n; ++t) {
    const auto p = soup.triangle_patch[t];
    bface[t] = p < is_building_patch.size() && is_building_patch[p];
  }
  const auto e = sorted_edges(soup.triangles, &bface);
  UnionFind uf(n);
  auto sorted_tri = [&](std::uint32_t t) {
    Triangle k = soup.triangles[t];
    std::sort(k.begin(), k.end());
    return k;
  };
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i + 1;
    while (j < e.size() && e[j].first == e[i].first) ++j;
    if (j - i == 2) {
      uf.unite(e[i].second, e[i + 1].second);
    } else if (j - i > 2) {
      // A wall line of touching buildings (roof, wall, wall, roof): each
      // building is consistently oriented, so a face continues across the
      // edge into a face running the other way that is not its coincident
      // twin (the neighbour's copy of the same wall). Unite where that
      // face is unique.
      const std::uint32_t a = static_cast<std::uint32_t>(e[i].first >> 32);
      for (std::size_t q = i; q < j; ++q) {
        const std::uint32_t f = e[q].second;
        const Triangle& tf = soup.triangles[f];
        int kf = 0;
        while (tf[kf] != a) ++kf;
        const bool f_from_a = edge_key(tf[kf], tf[(kf + 1) % 3]) == e[i].first;
        std::uint32_t only = UINT32_MAX;
        int candidates = 0;
        const Triangle sf = sorted_tri(f);
        for (std::size_t r = i; r < j; ++r) {
          const std::uint32_t g = e[r].second;
          if (g == f || sorted_tri(g) == sf) continue;
          const Triangle& tg = soup.triangles[g];
          int kg = 0;
          while (tg[kg] != a) ++kg;
          const bool g_from_a = edge_key(tg[kg], tg[(kg + 1) % 3]) == e[i].first;
          if (g_from_a != f_from_a) {
            ++candidates;
            only = g;
          }
        }
        if (candidates == 1) uf.unite(f, only);
      }
    }
    i = j;
  }
  std::vector<std::uint32_t> id(n, UINT32_MAX), root_id(n, UINT32_MAX);
  count = 0;
  for (std::uint32_t t = 0; t < n; ++t) {
    if (!bface[t]) continue;
    const auto r = uf.find(t);
    if (root_id[r] == UINT32_MAX) root_id[r] = static_cast<std::uint32_t>(count++);
    id[t] = root_id[r];
  }
  return id;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string where(const BuildingProblem& b) {
  return "building " + std::to_string(b.building) + " at (" + num(b.location.x) + ", " +
         num(b.location.y) + ", " + num(b.location.z) + ")";
}

std::string first_error(const ValidationResult& v) {
  for (const auto& d : v.diagnostics.items)
    if (d.severity == Severity::error) return d.kind + ": " + d.message;
  return "";
}

/// The faces `faces` of `input` as a soup of their own (points compacted).
TriangleSoup extract(const TriangleSoup& input, const std::vector<std::uint32_t>& faces) {
  TriangleSoup s;
  s.origin = input.origin;
  s.patch_names = input.patch_names;
  s.source_files = input.source_files;
  const bool have_source = input.triangle_source.size() == input.triangles.size();
  std::unordered_map<std::uint32_t, std::uint32_t> index;
  for (std::uint32_t t : faces) {
    Triangle tr = input.triangles[t];
    for (auto& v : tr) {
      auto [it, inserted] = index.emplace(v, static_cast<std::uint32_t>(s.points.size()));
      if (inserted) s.points.push_back(input.points[v]);
      v = it->second;
    }
    s.triangles.push_back(tr);
    s.triangle_patch.push_back(input.triangle_patch[t]);
    if (have_source) s.triangle_source.push_back(input.triangle_source[t]);
  }
  return s;
}

detail::PatchedMesh patched(const TriangleSoup& s) {
  return detail::PatchedMesh{s.points, s.triangles, s.triangle_patch};
}

/// Step 3 (issue 5, "True intersections next"): the domain without its
/// buildings minus the union of the building solids. Every building must be
/// a valid closed solid by itself (City4CFD writes each with its bottom);
/// the terrain under it is then cut out by the Boolean difference, so the
/// walls join the terrain where they meet it, whether or not the bottom
/// duplicated terrain triangles. Returns true when the result validates.
bool boolean_pass(const TriangleSoup& input, const std::vector<std::uint32_t>& building_of,
                  std::vector<BuildingProblem>& info, std::vector<char>& skipped,
                  const AssembleOptions& options, AssembleResult& result) {
  AssembleReport& rep = result.report;
  const std::size_t nb = info.size();
  std::vector<std::uint32_t> ground;
  std::vector<std::vector<std::uint32_t>> faces_of(nb);
  for (std::uint32_t t = 0; t < input.triangles.size(); ++t)
    (building_of[t] == UINT32_MAX ? ground : faces_of[building_of[t]]).push_back(t);
  TriangleSoup ground_soup = extract(input, ground);
  ValidationResult dv = validate(ground_soup, options.validation);
  if (!dv.valid() && dv.diagnostics.find("open_boundary", Severity::error) &&
      options.close_holes_max_edges > 0) {
    // LoD2.2: the terrain has gaps under buildings whose bottoms do not
    // duplicate terrain triangles; the gap is the footprint, flat.
    std::size_t added = 0;
    auto holes = close_planar_holes(ground_soup, options.close_holes_max_edges,
                                    "the domain without buildings", &added, true);
    for (auto& h : holes) {
      rep.holes_closed += h.closed;
      rep.holes.push_back(std::move(h));
    }
    rep.hole_faces_added += added;
    if (added > 0) dv = validate(ground_soup, options.validation);
    if (!dv.valid() && dv.diagnostics.find("self_intersection", Severity::error)) {
      // A fold: a terrain face along a gap that cannot be closed crosses
      // other terrain faces (LoD2.2 has one near a building). Without it the
      // gap is a plain one.
      std::unordered_map<std::uint64_t, std::uint32_t> use;
      for (const auto& t : ground_soup.triangles)
        for (int k = 0; k < 3; ++k) ++use[edge_key(t[k], t[(k + 1) % 3])];
      std::vector<char> drop(ground_soup.triangles.size(), 0);
      std::size_t dropped = 0;
      for (const auto& pr : detail::find_intersecting_pairs(
               ground_soup.points, ground_soup.triangles, options.validation.parallel))
        for (auto f : {pr.first, pr.second}) {
          const auto& t = ground_soup.triangles[f];
          bool border = false;
          for (int k = 0; k < 3; ++k) border |= use[edge_key(t[k], t[(k + 1) % 3])] == 1;
          if (border && !drop[f]) {
            drop[f] = 1;
            ++dropped;
            HoleReport h;
            h.where = "the domain without buildings";
            h.edges = 3;
            h.location =
                (ground_soup.points[t[0]] + ground_soup.points[t[1]] + ground_soup.points[t[2]]) /
                    3.0 +
                ground_soup.origin;
            h.closed = true;
            h.closed_as = "folded face removed";
            rep.holes.push_back(h);
          }
        }
      if (dropped > 0) {
        // Kept only if the domain without buildings then validates.
        const TriangleSoup before_soup = ground_soup;
        const auto before_holes = rep.holes;
        const std::size_t before_closed = rep.holes_closed, before_added = rep.hole_faces_added;
        TriangleSoup kept = ground_soup;
        kept.triangles.clear();
        kept.triangle_patch.clear();
        kept.triangle_source.clear();
        const bool have_source = ground_soup.triangle_source.size() == ground_soup.triangles.size();
        for (std::size_t f = 0; f < ground_soup.triangles.size(); ++f) {
          if (drop[f]) continue;
          kept.triangles.push_back(ground_soup.triangles[f]);
          kept.triangle_patch.push_back(ground_soup.triangle_patch[f]);
          if (have_source) kept.triangle_source.push_back(ground_soup.triangle_source[f]);
        }
        ground_soup = std::move(kept);
        // The gaps that stayed open are traced again, now without the fold.
        rep.holes.erase(std::remove_if(rep.holes.begin(), rep.holes.end(),
                                       [](const HoleReport& h) { return !h.closed; }),
                        rep.holes.end());
        added = 0;
        auto again = close_planar_holes(ground_soup, options.close_holes_max_edges,
                                        "the domain without buildings", &added, true);
        for (auto& h : again) {
          rep.holes_closed += h.closed;
          rep.holes.push_back(std::move(h));
        }
        rep.hole_faces_added += added;
        ValidationResult again_v = validate(ground_soup, options.validation);
        if (again_v.valid()) {
          dv = std::move(again_v);
        } else {
          ground_soup = before_soup;
          rep.holes.clear();
          for (const auto& h : before_holes)
            if (h.closed_as != "folded face removed") rep.holes.push_back(h);
          rep.holes_closed = before_closed;
          rep.hole_faces_added = before_added;
        }
      }
    }
  }
  if (!dv.valid()) {
    rep.notes.push_back(
        "cannot subtract the buildings from the domain: the domain without its buildings is not "
        "valid (" +
        first_error(dv) + ")");
    return false;
  }
  ValidationOptions quiet = options.validation;
  quiet.max_locations = 1;
  std::vector<detail::PatchedMesh> solids;
  std::vector<std::size_t> solid_building;
  std::vector<std::size_t> not_solid;
  for (std::size_t b = 0; b < nb; ++b) {
    if (skipped[b]) continue;
    TriangleSoup solid = extract(input, faces_of[b]);
    ValidationResult bv = validate(solid, quiet);
    if (!bv.valid() && info[b].open_edges > 0 && options.close_holes_max_edges > 0) {
      std::size_t added = 0;
      auto holes = close_planar_holes(solid, options.close_holes_max_edges,
                                      "building " + std::to_string(b), &added);
      bool any_closed = false;
      for (auto& h : holes) {
        rep.holes_closed += h.closed;
        any_closed |= h.closed;
        rep.holes.push_back(std::move(h));
      }
      rep.hole_faces_added += added;
      // A crack stitched by merging a rim point into the other rim adds no
      // face: validate again whenever a gap was closed, not only when faces
      // were added (buildings 31, 69 and 111 of Delft LoD2.2).
      if (any_closed) bv = validate(solid, quiet);
    }
    if (!bv.valid() && options.building_merge_tolerance > 0) {
      // A crack whose rims run a few millimetres apart and cross (a roof
      // ridge written twice): join the rims, then close what is left.
      TriangleSoup merged = extract(input, faces_of[b]);
      const std::size_t points = merge_close_points(merged, options.building_merge_tolerance);
      if (points > 0) {
        std::vector<HoleReport> holes;
        std::size_t added = 0;
        if (options.close_holes_max_edges > 0)
          holes = close_planar_holes(merged, options.close_holes_max_edges,
                                     "building " + std::to_string(b), &added);
        ValidationResult mv = validate(merged, quiet);
        if (mv.valid()) {
          for (auto& h : holes) {
            rep.holes_closed += h.closed;
            rep.holes.push_back(std::move(h));
          }
          rep.hole_faces_added += added;
          ++rep.buildings_repaired;
          char buf[64];
          std::snprintf(buf, sizeof buf, "%g", options.building_merge_tolerance);
          rep.notes.push_back("repaired " + where(info[b]) + ": merged " + std::to_string(points) +
                              " points closer than " + buf + " (" + first_error(bv) + ")");
          bv = std::move(mv);
        }
      }
    }
    if (!bv.valid()) {
      info[b].what = "not a valid closed solid by itself (" + first_error(bv) + ")";
      not_solid.push_back(b);
      continue;
    }
    solids.push_back(patched(bv.domain.surface));
    solid_building.push_back(b);
  }
  auto fail_with = [&](const std::vector<std::size_t>& bad, const std::string& why) {
    rep.problems.clear();
    for (std::size_t b = 0; b < nb; ++b)
      if (skipped[b]) rep.problems.push_back(info[b]);
    for (std::size_t b : bad) rep.problems.push_back(info[b]);
    rep.notes.push_back(why);
  };
  if (!not_solid.empty() && !options.skip_bad_buildings) {
    fail_with(not_solid, std::to_string(not_solid.size()) +
                             " buildings are not closed solids by themselves, so their "
                             "intersections cannot be resolved");
    return false;
  }
  for (std::size_t b : not_solid) {
    skipped[b] = 1;
    info[b].skipped = true;
    ++rep.buildings_skipped;
    rep.notes.push_back("left out " + where(info[b]) + ": " + info[b].what);
  }
  if (options.close_gaps && options.snap_tolerance > 0) {
    // Gaps below the tolerance between buildings (gaps.cpp), before the
    // union, so the Boolean step never makes a slot of them.
    GapReport& g = rep.gaps;
    g = GapReport{};
    g.tolerance = options.snap_tolerance;
    g.margin = options.touch_offset > 0 ? options.touch_offset : 0.01 * options.snap_tolerance;
    const detail::GapOutcome o = detail::close_gaps_between_solids(solids, g.tolerance, g.margin);
    g.buildings_changed = o.changed.size();
    g.vertices_moved = o.vertices_moved;
    g.vertices_lowered = o.vertices_lowered;
    g.vertices_unplaced = o.vertices_unplaced;
    g.vertices_kept = o.vertices_kept;
    g.vertices_kept_tilting = o.vertices_kept_tilting;
    g.vertices_in_contact = o.vertices_in_contact;
    g.max_displacement = o.max_displacement;
    for (std::size_t i : o.changed) g.building_ids.push_back(solid_building[i]);
    for (const auto& [i, why] : o.reverted) {
      g.reverted.emplace_back(solid_building[i], why);
      rep.notes.push_back("kept " + where(info[solid_building[i]]) +
                          " as it was: closing its gaps to other buildings made " + why);
    }
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "closed gaps narrower than %g between buildings: moved %zu vertices of %zu "
                  "buildings onto their neighbours, %g inside (%zu bottom vertices also down), "
                  "max displacement %.3g; %zu buildings kept as they were; not moved: %zu "
                  "vertices with no fluid between (roof steps: left to snapping), %zu with no "
                  "point inside the neighbour found, %zu whose move would turn a face over, %zu "
                  "whose wall facing the neighbour would move only in part (tilt into a wedge)",
                  g.tolerance, g.vertices_moved, g.buildings_changed, g.margin, g.vertices_lowered,
                  g.max_displacement, g.reverted.size(), g.vertices_in_contact, g.vertices_unplaced,
                  g.vertices_kept, g.vertices_kept_tilting);
    rep.notes.push_back(buf);
  }
  detail::SubtractOptions sopt;
  sopt.touch_offset = options.touch_offset;
  detail::SubtractResult sr = detail::subtract_solids(patched(dv.domain.surface), solids, sopt);
  if (!sr.ok) {
    rep.notes.push_back(sr.error);
    return false;
  }
  std::vector<std::size_t> failed;
  for (const auto& [i, why] : sr.rejected_solids) {
    const std::size_t b = solid_building[i];
    info[b].what = "not given to CGAL corefinement: " + why;
    failed.push_back(b);
  }
  for (std::size_t i : sr.failed_solids) {
    const std::size_t b = solid_building[i];
    info[b].what = "CGAL corefinement could not unite it with the buildings it overlaps";
    failed.push_back(b);
  }
  for (std::size_t i : sr.failed_subtraction) {
    const std::size_t b = solid_building[i];
    info[b].what =
        "CGAL corefinement could not subtract it (with the buildings whose boxes overlap it) from "
        "the domain: the result would not be a 2-manifold (where it meets the terrain or its "
        "neighbours, a sliver of zero thickness)";
    failed.push_back(b);
  }
  if (!failed.empty() && !options.skip_bad_buildings) {
    fail_with(failed, std::to_string(failed.size()) + " buildings could not be united");
    return false;
  }
  for (std::size_t b : failed) {
    skipped[b] = 1;
    info[b].skipped = true;
    ++rep.buildings_skipped;
    rep.notes.push_back("left out " + where(info[b]) + ": " + info[b].what);
  }
  // The Boolean result rounded to doubles: to nearest first, then CGAL's
  // interval approximations. Rounding can make a micrometre sliver cross a
  // neighbour or two points fall on one; each rounding is validated, and
  // one whose only fault is a self-intersection gets its edges far below
  // any accuracy collapsed (corners included), kept only if then valid.
  auto rounded = [&](detail::PatchedMesh& m, TriangleSoup& out, std::string& note) {
    out = TriangleSoup{};
    out.origin = input.origin;
    out.patch_names = input.patch_names;
    out.source_files = input.source_files;
    out.points = std::move(m.points);
    out.triangles = std::move(m.triangles);
    out.triangle_patch = std::move(m.patch);
    ValidationResult v = validate(out, options.validation);
    if (!v.valid() && v.diagnostics.find("self_intersection", Severity::error) &&
        options.collapse_corner_edges_relative > 0) {
      ValidationOptions no_intersections = options.validation;
      no_intersections.check_self_intersections = false;
      ValidationResult oriented = validate(out, no_intersections);
      if (oriented.valid()) {
        TriangleSoup s = oriented.domain.surface;
        BoundingBox box;
        for (const auto& p : s.points) box.add(p);
        const double tiny = options.collapse_corner_edges_relative * box.diagonal();
        ValidationResult cv;
        const CollapseReport cr =
            collapse_short_edges(s, tiny, options.sharp_angle_deg, options.validation, &cv, tiny);
        if (cr.collapsed > 0 && !cr.reverted) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "the rounded Boolean result intersected itself; collapsing %zu edges "
                        "shorter than %.3g made it valid",
                        cr.collapsed, tiny);
          note = buf;
          out = std::move(s);
          v = std::move(cv);
        }
      }
    }
    return v;
  };
  TriangleSoup out;
  std::string note;
  ValidationResult v = rounded(sr.mesh_nearest, out, note);
  if (!v.valid()) {
    const std::string nearest_error = first_error(v);
    note.clear();
    v = rounded(sr.mesh, out, note);
    rep.notes.push_back("rounded to nearest, the Boolean result was not valid (" +
                        nearest_error.substr(0, 120) + "); " +
                        (v.valid() ? "CGAL's interval approximations were"
                                   : "CGAL's interval approximations were not either"));
  }
  if (!note.empty()) rep.notes.push_back(note);
  if (!v.valid()) {
    rep.notes.push_back("the Boolean result is not a valid domain (" + first_error(v) + ")");
    return false;
  }
  {
    // Subtracting buildings can seal off pockets of fluid: thin wedges
    // between a building's (offset) bottom and terrain that dips below it,
    // a cavity between touching roofs. No wind reaches them (the merged
    // City4CFD geometry of thesis §2.4 is the one boundary of the CFD
    // domain, the air the flow can fill), so as many fluid regions
    // as the domain without buildings had are kept, the largest, and the
    // rest (each with building faces) is filled in and reported.
    auto regions = [](const Domain& d) {
      std::vector<std::size_t> r;
      for (std::size_t k = 0; k < d.shells.size(); ++k)
        if (d.shells[k].nesting_depth == 0 && d.shells[k].volume > 0) r.push_back(k);
      return r;
    };
    const std::size_t keep = regions(dv.domain).size();
    std::vector<std::size_t> fluid = regions(v.domain);
    if (fluid.size() > keep) {
      const Domain& D = v.domain;
      std::sort(fluid.begin(), fluid.end(), [&](std::size_t a, std::size_t b) {
        return D.shells[a].volume > D.shells[b].volume;
      });
      std::vector<char> has_building(D.shells.size(), 0);
      for (std::size_t t = 0; t < D.surface.triangles.size(); ++t) {
        const auto p = D.surface.triangle_patch[t];
        if (starts_with_ci(D.surface.patch_names[p], options.building_prefix))
          has_building[D.triangle_shell[t]] = 1;
      }
      std::vector<char> drop(D.shells.size(), 0);
      std::size_t dropped = 0;
      double volume = 0, largest = 0;
      for (std::size_t k = keep; k < fluid.size(); ++k)
        if (has_building[fluid[k]]) {
          drop[fluid[k]] = 1;
          ++dropped;
          volume += D.shells[fluid[k]].volume;
          largest = std::max(largest, D.shells[fluid[k]].volume);
        }
      if (dropped > 0) {
        TriangleSoup sealed = D.surface;
        sealed.triangles.clear();
        sealed.triangle_patch.clear();
        sealed.triangle_source.clear();
        for (std::size_t t = 0; t < D.surface.triangles.size(); ++t) {
          if (drop[D.triangle_shell[t]]) continue;
          sealed.triangles.push_back(D.surface.triangles[t]);
          sealed.triangle_patch.push_back(D.surface.triangle_patch[t]);
        }
        ValidationResult sv = validate(sealed, options.validation);
        if (sv.valid()) {
          char buf[256];
          std::snprintf(buf, sizeof buf,
                        "filled %zu sealed pockets of fluid between buildings and the terrain "
                        "(%.3g in all, the largest %.3g; no flow reaches them)",
                        dropped, volume, largest);
          rep.notes.push_back(buf);
          rep.sealed_pockets_filled = dropped;
          rep.sealed_pocket_volume = volume;
          out = std::move(sealed);
          v = std::move(sv);
        }
      }
    }
  }
  rep.intersections_resolved = true;
  rep.solids_united = solids.size() - failed.size();
  rep.solid_clusters = sr.clusters;
  rep.offset_distance = options.touch_offset;
  rep.buildings_offset = sr.offset_solids.size();
  rep.offset_groups = sr.offset_clusters;
  rep.buildings_offset_scaled = sr.offset_scaled;
  rep.offset_max_displacement = sr.offset_max_displacement;
  rep.offset_building_ids.clear();
  for (std::size_t i : sr.offset_solids) rep.offset_building_ids.push_back(solid_building[i]);
  if (!sr.offset_solids.empty()) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "offset %zu buildings (%zu groups) outward by %g before the Boolean step: "
                  "unoffset, their union or its difference from the domain would not be a "
                  "2-manifold (touching along a line or a point, a footprint on the terrain's "
                  "edges); overlapping, it is. Points moved at most %.3g; %zu scaled about "
                  "their centre instead of mitered; ids in the report's touch_offset",
                  sr.offset_solids.size(), sr.offset_clusters, options.touch_offset,
                  sr.offset_max_displacement, sr.offset_scaled);
    rep.notes.push_back(buf);
  }
  if (sr.subtracted_per_group)
    rep.notes.push_back(
        "the one-shot difference failed: the building groups were subtracted one "
        "at a time");
  rep.notes.push_back("subtracted the union of " + std::to_string(rep.solids_united) +
                      " building solids (" + std::to_string(sr.clusters) +
                      " groups with overlapping boxes) from the domain without buildings "
                      "(CGAL corefinement, exact constructions)");
  rep.problems.clear();
  for (std::size_t b = 0; b < nb; ++b)
    if (skipped[b]) rep.problems.push_back(info[b]);
  result.validation = std::move(v);
  result.assembled = std::move(out);
  return true;
}

}  // namespace

TriangleSoup remove_coincident_faces(TriangleSoup soup, const std::vector<char>& is_building_patch,
                                     AssembleReport& report) {
  std::vector<std::uint32_t> kept;
  return remove_coincident(std::move(soup), is_building_patch, report, kept);
}

namespace {
AssembleResult assemble_in_this_thread(TriangleSoup input, const AssembleOptions& options);
}  // namespace

// One thread for the whole assembly. CGAL 5.5's corefinement breaks ties
// between its face and edge boxes by their memory addresses (ID_FROM_BOX_ADDRESS
// in Corefinement/intersection_impl.h), so its triangulation of the Boolean
// result follows the heap's allocation history; the validations inside
// assembly sort and search for intersections on TBB's threads, whose work
// stealing (and so which thread allocated what) depends on the machine's
// load. LoD2.2 came out in one of several variants, and with the snapping
// rules one of them did not validate (AssembleDelft.LoD22 failed under
// `ctest -j2` and passed alone). In one thread the allocation history is the
// same on every run; on a heap of its own (DeterministicHeapScope) it no
// longer depends on what the process allocated before either — the path of
// the input file gave three different domains for three spellings of it.
AssembleResult assemble(TriangleSoup input, const AssembleOptions& options) {
  tbb::task_arena one_thread(1);
  return one_thread.execute([&] {
    std::optional<AssembleResult> on_own_heap;
    {
      DeterministicHeapScope heap;
      // The arrays copied onto the private heap, so that how the caller's
      // vectors grew (their spare capacity decides which later push_back
      // allocates) does not matter either; the file names stay where they
      // are, their lengths being what must not matter.
      std::vector<std::string> files = std::move(input.source_files);
      TriangleSoup own = input;
      own.source_files = std::move(files);
      input = TriangleSoup();
      on_own_heap.emplace(assemble_in_this_thread(std::move(own), options));
    }
    // Copied out to the ordinary heap, so the private one is given back now
    // rather than when the caller drops the result.
    return AssembleResult(*on_own_heap);
  });
}

namespace {
AssembleResult assemble_in_this_thread(TriangleSoup input, const AssembleOptions& options) {
  AssembleResult result;
  AssembleReport& rep = result.report;
  rep.triangles_in = input.triangles.size();
  if (input.triangle_patch.size() != input.triangles.size())
    input.triangle_patch.resize(input.triangles.size(), input.patch_index("default"));
  for (auto& tr : input.triangles)
    for (auto v : tr)
      if (v >= input.points.size()) {
        // validate() says which faces; nothing to assemble.
        result.validation = validate(std::move(input), options.validation);
        return result;
      }
  merge_vertices(input, 0.0);
  {
    BoundingBox box;
    for (const auto& p : input.points) box.add(p);
    check_snap_tolerance(options.snap_tolerance, box);  // absurd values before any work
  }

  std::vector<char> is_building(input.patch_names.size(), 0);
  std::vector<std::size_t> patch_faces(input.patch_names.size(), 0);
  for (auto p : input.triangle_patch) ++patch_faces[p];
  for (std::size_t p = 0; p < input.patch_names.size(); ++p) {
    is_building[p] = starts_with_ci(input.patch_names[p], options.building_prefix);
    if (patch_faces[p] > 0) rep.patch_names_in.push_back(input.patch_names[p]);
  }

  {
    // Fluid volume as read: defined only when the input is already valid
    // without its intersection test (City4CFD output never is: its
    // coincident faces are an error).
    ValidationOptions quick = options.validation;
    quick.check_self_intersections = false;
    const ValidationResult before = validate(input, quick);
    if (before.valid()) {
      rep.volume_before_defined = true;
      rep.volume_before = before.domain.enclosed_volume;
    }
  }

  std::size_t building_count = 0;
  const std::vector<std::uint32_t> building_of =
      building_shells(input, is_building, building_count);
  rep.buildings_in = building_count;
  // Per building, as read: faces, box, edges used by one of its faces only.
  std::vector<BuildingProblem> info(building_count);
  for (std::size_t b = 0; b < building_count; ++b) info[b].building = b;
  for (std::uint32_t t = 0; t < input.triangles.size(); ++t) {
    const auto b = building_of[t];
    if (b == UINT32_MAX) continue;
    ++info[b].faces;
    for (auto v : input.triangles[t]) info[b].bbox.add(input.user_point(v));
  }
  {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> e;  // (edge, building)
    for (std::uint32_t t = 0; t < input.triangles.size(); ++t) {
      const auto b = building_of[t];
      if (b == UINT32_MAX) continue;
      for (int k = 0; k < 3; ++k)
        e.emplace_back(edge_key(input.triangles[t][k], input.triangles[t][(k + 1) % 3]), b);
    }
    std::sort(e.begin(), e.end());
    for (std::size_t i = 0; i < e.size();) {
      std::size_t j = i + 1;
      while (j < e.size() && e[j] == e[i]) ++j;
      if (j - i == 1) ++info[e[i].second].open_edges;
      i = j;
    }
  }
  for (auto& b : info) b.location = b.bbox.center();

  std::vector<char> skipped(building_count, 0);
  bool boolean_tried = false;
  for (;;) {
    ++rep.passes;
    TriangleSoup work;
    work.origin = input.origin;
    work.points = input.points;
    work.patch_names = input.patch_names;
    work.source_files = input.source_files;
    std::vector<std::uint32_t> work_to_input;
    const bool have_source = input.triangle_source.size() == input.triangles.size();
    for (std::uint32_t t = 0; t < input.triangles.size(); ++t) {
      const auto b = building_of[t];
      if (b != UINT32_MAX && skipped[b]) continue;
      work.triangles.push_back(input.triangles[t]);
      work.triangle_patch.push_back(input.triangle_patch[t]);
      if (have_source) work.triangle_source.push_back(input.triangle_source[t]);
      work_to_input.push_back(t);
    }
    AssembleReport counts;
    std::vector<std::uint32_t> kept;
    TriangleSoup assembled = remove_coincident(std::move(work), is_building, counts, kept);
    for (auto& k : kept) k = work_to_input[k];
    rep.identical_copies_removed = counts.identical_copies_removed;
    rep.coincident_pairs_removed = counts.coincident_pairs_removed;
    rep.coincident_building_terrain = counts.coincident_building_terrain;
    rep.coincident_building_building = counts.coincident_building_building;
    rep.points_merged = counts.points_merged;

    result.validation = validate(assembled, options.validation);
    result.assembled = std::move(assembled);
    if (result.valid()) break;

    // Diagnose per building: what in the assembled surface still fails.
    const TriangleSoup& s = result.assembled;
    for (auto& b : info)
      if (!skipped[b.building]) {
        b.intersecting_pairs = b.coplanar_overlaps = b.non_manifold_edges = b.border_edges = 0;
        b.partners.clear();
      }
    std::vector<std::set<std::string>> partners(building_count);
    auto owner = [&](std::uint32_t t) { return building_of[kept[t]]; };
    auto name_of = [&](std::uint32_t t) {
      const auto b = owner(t);
      return b == UINT32_MAX ? s.patch_names[s.triangle_patch[t]] : "building " + std::to_string(b);
    };
    const auto e = sorted_edges(s.triangles);
    std::size_t terrain_problems = 0;
    for (std::size_t i = 0; i < e.size();) {
      std::size_t j = i + 1;
      while (j < e.size() && e[j].first == e[i].first) ++j;
      if (j - i != 2)
        for (std::size_t k = i; k < j; ++k) {
          const auto b = owner(e[k].second);
          if (b == UINT32_MAX) {
            ++terrain_problems;
            continue;
          }
          (j - i == 1 ? info[b].border_edges : info[b].non_manifold_edges) += 1;
          for (std::size_t q = i; q < j; ++q)
            if (q != k && owner(e[q].second) != b) partners[b].insert(name_of(e[q].second));
        }
      i = j;
    }
    if (options.validation.check_self_intersections) {
      const auto pairs =
          detail::find_intersecting_pairs(s.points, s.triangles, options.validation.parallel);
      rep.intersecting_pairs_after_coincidences = pairs.size();
      rep.coplanar_overlaps_after_coincidences = 0;
      for (const auto& p : pairs) {
        rep.coplanar_overlaps_after_coincidences += p.coplanar_overlap;
        for (auto [t, u] : {std::pair{p.first, p.second}, std::pair{p.second, p.first}}) {
          const auto b = owner(t);
          if (b == UINT32_MAX) {
            ++terrain_problems;
            continue;
          }
          ++info[b].intersecting_pairs;
          info[b].coplanar_overlaps += p.coplanar_overlap;
          if (owner(u) != b) partners[b].insert(name_of(u));
        }
      }
    }
    std::vector<std::size_t> bad;
    for (std::size_t b = 0; b < building_count; ++b) {
      if (skipped[b]) continue;
      BuildingProblem& pb = info[b];
      if (pb.intersecting_pairs + pb.non_manifold_edges + pb.border_edges == 0) continue;
      pb.partners.assign(partners[b].begin(), partners[b].end());
      std::string w;
      auto add = [&](const std::string& part) { w += (w.empty() ? "" : "; ") + part; };
      if (pb.open_edges > 0)
        add("not a closed solid as read (" + std::to_string(pb.open_edges) +
            " edges used by only one of its faces)");
      if (pb.intersecting_pairs > 0)
        add(std::to_string(pb.intersecting_pairs) + " face pairs intersect (" +
            std::to_string(pb.coplanar_overlaps) +
            " overlapping in a common plane: walls that do not match face for face)");
      if (pb.non_manifold_edges > 0)
        add(std::to_string(pb.non_manifold_edges) + " edges shared by more than two faces");
      if (pb.border_edges > 0)
        add(std::to_string(pb.border_edges) + " open edges left after joining it to the terrain");
      if (!pb.partners.empty()) {
        std::string with;
        for (std::size_t k = 0; k < pb.partners.size() && k < 6; ++k)
          with += (k ? ", " : "") + pb.partners[k];
        if (pb.partners.size() > 6) with += ", …";
        add("with " + with);
      }
      pb.what = w;
      bad.push_back(b);
    }
    rep.problems.clear();
    for (std::size_t b = 0; b < building_count; ++b)
      if (skipped[b]) rep.problems.push_back(info[b]);
    for (std::size_t b : bad) rep.problems.push_back(info[b]);
    if (options.resolve_intersections && !bad.empty() && !boolean_tried) {
      boolean_tried = true;
      const std::vector<BuildingProblem> info_before = info;
      const std::vector<char> skipped_before = skipped;
      const AssembleReport report_before = rep;
      if (boolean_pass(input, building_of, info, skipped, options, result)) break;
      if (options.close_gaps && rep.gaps.buildings_changed > 0) {
        // Moved walls can meet their neighbours in ways the Boolean result
        // does not survive rounding in: then it is done again as read,
        // gaps open (and said so).
        const std::string why = rep.notes.empty() ? "" : rep.notes.back();
        info = info_before;
        skipped = skipped_before;
        rep = report_before;
        AssembleOptions open = options;
        open.close_gaps = false;
        const bool ok = boolean_pass(input, building_of, info, skipped, open, result);
        rep.notes.push_back("with the gaps between buildings closed the Boolean step failed (" +
                            why.substr(0, 160) + "); done again with the gaps as read");
        if (ok) break;
      }
      // Fall back to what exact coincidences achieve (the report above).
      for (auto& p : rep.problems) p.skipped = skipped[p.building];
    }
    if (!options.skip_bad_buildings || bad.empty()) {
      if (bad.empty() && terrain_problems > 0)
        rep.notes.push_back("the remaining problems are not in building faces (" +
                            std::to_string(terrain_problems) +
                            " face incidences on other patches): see the validation diagnostics");
      break;
    }
    for (std::size_t b : bad) {
      if (skipped[b]) continue;
      skipped[b] = 1;
      info[b].skipped = true;
      ++rep.buildings_skipped;
      rep.notes.push_back("left out building " + std::to_string(b) + " at (" +
                          num(info[b].location.x) + ", " + num(info[b].location.y) + ", " +
                          num(info[b].location.z) + "): " + info[b].what);
    }
    for (auto& p : rep.problems) p.skipped = skipped[p.building];
  }

  if (result.valid() && options.collapse_edges_relative > 0) {
    // Needles and slivers (issue 5, "Clean what is left"): City4CFD's
    // terrain TIN meets building footprints in edges of millimetres.
    TriangleSoup surface = result.validation.domain.surface;
    BoundingBox box;
    for (const auto& p : surface.points) box.add(p);
    ValidationResult collapsed;
    rep.collapse = collapse_short_edges(surface, options.collapse_edges_relative * box.diagonal(),
                                        options.sharp_angle_deg, options.validation, &collapsed);
    if (rep.collapse.collapsed > 0) result.validation = std::move(collapsed);
    if (!rep.collapse.note.empty()) rep.notes.push_back(rep.collapse.note);
    if (rep.intersections_resolved && options.collapse_corner_edges_relative > 0) {
      // Rounding the Boolean step's exact intersection points to doubles
      // leaves edges down to 1e-15 between corners (offset buildings whose
      // facades were coplanar): collapse those too, where that stays valid.
      TriangleSoup again = result.validation.domain.surface;
      const double tiny = options.collapse_corner_edges_relative * box.diagonal();
      ValidationResult cv;
      const CollapseReport cr =
          collapse_short_edges(again, tiny, options.sharp_angle_deg, options.validation, &cv, tiny);
      rep.collapse.corner_reverted = cr.reverted;
      if (cr.collapsed > 0) {
        rep.collapse.corner_collapsed = cr.collapsed;
        rep.collapse.collapsed += cr.collapsed;
        rep.collapse.volume_change += cr.volume_change;
        rep.collapse.shortest_edge_after = cr.shortest_edge_after;
        rep.collapse.smallest_angle_deg_after = cr.smallest_angle_deg_after;
        result.validation = std::move(cv);
      }
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "collapsed %zu edges shorter than %.3g between corners (Boolean rounding)%s",
                    cr.collapsed, tiny, cr.reverted ? " (reverted: the result was not valid)" : "");
      rep.notes.push_back(buf);
    }
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "collapsed %zu of %zu edges shorter than %.3g (%zu kept: both ends on features, "
                  "%zu kept: would bend a face); shortest edge %.3g -> %.3g, smallest angle "
                  "%.3g -> %.3g deg, volume change %.3g",
                  rep.collapse.collapsed, rep.collapse.candidates, rep.collapse.max_length,
                  rep.collapse.kept_feature, rep.collapse.kept_geometry,
                  rep.collapse.shortest_edge_before, rep.collapse.shortest_edge_after,
                  rep.collapse.smallest_angle_deg_before, rep.collapse.smallest_angle_deg_after,
                  rep.collapse.volume_change);
    rep.notes.push_back(buf);
  }
  if (result.valid() && options.snap_tolerance > 0) {
    // Geometric tolerance (core/assemble/snap.cpp).
    TriangleSoup surface = result.validation.domain.surface;
    std::vector<char> bpatch(surface.patch_names.size(), 0);
    for (std::size_t p = 0; p < surface.patch_names.size(); ++p)
      bpatch[p] = starts_with_ci(surface.patch_names[p], options.building_prefix);
    ValidationResult snapped;
    rep.snap = snap_to_tolerance(surface, options.snap_tolerance, options.sharp_angle_deg, bpatch,
                                 options.validation, &snapped);
    if (rep.snap.applied) result.validation = std::move(snapped);
    if (!rep.snap.note.empty()) rep.notes.push_back(rep.snap.note);
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "snapped to tolerance %.3g: %zu vertices merged (%zu groups), %zu inserted "
                  "into edges, %zu faces removed, %zu vertices kept in place (%zu sharp folds "
                  "and %zu sharp edges meeting at under 10 degrees avoided); max displacement "
                  "%.3g, fluid volume %.8g -> %.8g",
                  rep.snap.tolerance, rep.snap.vertices_merged, rep.snap.clusters,
                  rep.snap.vertices_onto_edges, rep.snap.faces_removed, rep.snap.vertices_kept,
                  rep.snap.folds_prevented, rep.snap.narrow_angles_prevented,
                  rep.snap.max_displacement, rep.snap.volume_before, rep.snap.volume_after);
    if (rep.snap.applied) rep.notes.push_back(buf);
  }
  if (!rep.holes.empty()) {
    std::size_t open = 0;
    for (const auto& h : rep.holes) open += !h.closed;
    std::map<std::string, std::size_t> how;
    for (const auto& h : rep.holes)
      if (h.closed) ++how[h.closed_as];
    std::string ways;
    for (const auto& [k, n] : how) ways += (ways.empty() ? "" : ", ") + std::to_string(n) + " " + k;
    rep.notes.push_back("closed " + std::to_string(rep.holes_closed) + " gaps (" + ways +
                        ") with " + std::to_string(rep.hole_faces_added) + " new faces" +
                        (open ? "; " + std::to_string(open) + " gaps could not be closed" : ""));
  }
  const TriangleSoup& out = result.valid() ? result.validation.domain.surface : result.assembled;
  rep.triangles_out = out.triangles.size();
  if (result.valid()) {
    rep.volume_after = result.validation.domain.enclosed_volume;
    std::vector<char> bpatch(out.patch_names.size(), 0);
    for (std::size_t p = 0; p < out.patch_names.size(); ++p)
      bpatch[p] = starts_with_ci(out.patch_names[p], options.building_prefix);
    // A building standing on the terrain joins the terrain's shell; count
    // building solids as connected sets of building faces instead.
    std::size_t c = 0;
    building_shells(out, bpatch, c);
    rep.buildings_out = c;
  }
  rep.notes.insert(
      rep.notes.begin(),
      "removed " + std::to_string(rep.coincident_pairs_removed) + " coincident face pairs (" +
          std::to_string(rep.coincident_building_terrain) + " building faces on another patch, " +
          std::to_string(rep.coincident_building_building) +
          " partition-wall pairs between buildings) and " +
          std::to_string(rep.identical_copies_removed) + " identical copies" +
          (rep.intersections_resolved
               ? "; that left " + std::to_string(rep.intersecting_pairs_after_coincidences) +
                     " intersecting face pairs (" +
                     std::to_string(rep.coplanar_overlaps_after_coincidences) +
                     " coplanar overlaps), so the result comes from the Boolean step instead"
               : ""));
  return result;
}
}  // namespace

}  // namespace urbanvoro
