#pragma once
// What a polyMesh must satisfy for OpenFOAM (thesis §2.3.1), checked
// independently of the quality module: closed cells, consistent orientation,
// OpenFOAM face order, closed boundary, volumes that add up.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "core/voronoi/polymesh.h"

namespace urbanvoro::test {

inline std::vector<std::uint32_t> face_loop(const PolyMesh& m, std::size_t f) {
  return {m.face_points.begin() + m.face_offsets[f], m.face_points.begin() + m.face_offsets[f + 1]};
}

inline Vec3 newell_area(const PolyMesh& m, std::size_t f) {
  const auto l = face_loop(m, f);
  Vec3 a{};
  for (std::size_t i = 0; i < l.size(); ++i)
    a += cross(m.points[l[i]], m.points[l[(i + 1) % l.size()]]);
  return 0.5 * a;
}

inline Vec3 point_average(const PolyMesh& m, std::size_t f) {
  const auto l = face_loop(m, f);
  Vec3 c{};
  for (auto p : l) c += m.points[p];
  return c / double(l.size());
}

/// Divergence-theorem volume of each cell from its outward faces.
inline std::vector<double> divergence_volumes(const PolyMesh& m) {
  std::vector<double> v(m.cell_count, 0.0);
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    const double x = dot(point_average(m, f), newell_area(m, f)) / 3.0;
    v[m.owner[f]] += x;
    if (f < m.internal_face_count()) v[m.neighbour[f]] -= x;
  }
  return v;
}

inline double boundary_volume(const PolyMesh& m) {
  double v = 0;
  for (std::size_t f = m.internal_face_count(); f < m.face_count(); ++f)
    v += dot(point_average(m, f), newell_area(m, f)) / 3.0;
  return v;
}

/// Directed edges of the given faces: each undirected edge must appear once
/// in each direction for a closed, consistently oriented surface.
inline std::string closed_surface_problem(const PolyMesh& m,
                                          const std::vector<std::pair<std::size_t, bool>>& faces) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (auto [f, flip] : faces) {
    auto l = face_loop(m, f);
    if (flip) std::reverse(l.begin(), l.end());
    for (std::size_t i = 0; i < l.size(); ++i) ++directed[{l[i], l[(i + 1) % l.size()]}];
  }
  for (const auto& [e, n] : directed) {
    if (n != 1)
      return "edge " + std::to_string(e.first) + "-" + std::to_string(e.second) + " used " +
             std::to_string(n) + " times in one direction";
    if (!directed.count({e.second, e.first}))
      return "edge " + std::to_string(e.first) + "-" + std::to_string(e.second) + " is open";
  }
  return {};
}

/// The same mesh bit for bit: points, faces, owner/neighbour, patches,
/// cells (determinism, issue 4).
inline ::testing::AssertionResult identical_polymesh(const PolyMesh& a, const PolyMesh& b) {
  if (a.points.size() != b.points.size())
    return ::testing::AssertionFailure()
           << a.points.size() << " vs " << b.points.size() << " points";
  for (std::size_t i = 0; i < a.points.size(); ++i)
    if (!(a.points[i] == b.points[i]))
      return ::testing::AssertionFailure() << "point " << i << " differs";
  if (a.face_offsets != b.face_offsets || a.face_points != b.face_points)
    return ::testing::AssertionFailure() << "face loops differ";
  if (a.owner != b.owner || a.neighbour != b.neighbour)
    return ::testing::AssertionFailure() << "owner/neighbour differ";
  if (a.cell_count != b.cell_count || a.patches.size() != b.patches.size())
    return ::testing::AssertionFailure() << "cells or patches differ";
  for (std::size_t p = 0; p < a.patches.size(); ++p)
    if (a.patches[p].name != b.patches[p].name || a.patches[p].start != b.patches[p].start ||
        a.patches[p].size != b.patches[p].size || a.patches[p].type != b.patches[p].type)
      return ::testing::AssertionFailure() << "patch " << p << " differs";
  return ::testing::AssertionSuccess();
}

inline ::testing::AssertionResult valid_polymesh(const PolyMesh& m) {
  const std::size_t nf = m.face_count(), ni = m.internal_face_count();
  if (m.face_offsets.size() != nf + 1) return ::testing::AssertionFailure() << "face_offsets size";
  if (m.cell_site.size() != m.cell_count) return ::testing::AssertionFailure() << "cell_site size";
  for (const Vec3& p : m.points)
    if (!is_finite(p)) return ::testing::AssertionFailure() << "non-finite point";
  for (std::size_t f = 0; f < nf; ++f) {
    auto l = face_loop(m, f);
    if (l.size() < 3)
      return ::testing::AssertionFailure() << "face " << f << " has " << l.size() << " points";
    std::set<std::uint32_t> distinct(l.begin(), l.end());
    if (distinct.size() != l.size())
      return ::testing::AssertionFailure() << "face " << f << " repeats a point";
    for (auto p : l)
      if (p >= m.points.size())
        return ::testing::AssertionFailure() << "face " << f << " point out of range";
    if (m.owner[f] < 0 || std::size_t(m.owner[f]) >= m.cell_count)
      return ::testing::AssertionFailure() << "face " << f << " owner out of range";
  }
  for (std::size_t f = 0; f < ni; ++f) {
    if (m.owner[f] >= m.neighbour[f])
      return ::testing::AssertionFailure() << "face " << f << " owner >= neighbour";
    if (f > 0 && std::make_pair(m.owner[f - 1], m.neighbour[f - 1]) >=
                     std::make_pair(m.owner[f], m.neighbour[f]))
      return ::testing::AssertionFailure()
             << "internal face " << f << " not in upper-triangular order";
    // Orientation: the bisector face of sites a→b has (x − a)·n > 0.
    if (dot(newell_area(m, f), m.cell_site[m.neighbour[f]] - m.cell_site[m.owner[f]]) <= 0)
      return ::testing::AssertionFailure()
             << "internal face " << f << " points from neighbour to owner";
  }
  for (std::size_t f = ni; f < nf; ++f)
    if (dot(newell_area(m, f), point_average(m, f) - m.cell_site[m.owner[f]]) <= 0)
      return ::testing::AssertionFailure() << "boundary face " << f << " points into the domain";
  std::size_t next = ni;
  for (const auto& p : m.patches) {
    if (p.start != next)
      return ::testing::AssertionFailure() << "patch " << p.name << " does not start at " << next;
    next += p.size;
  }
  if (next != nf)
    return ::testing::AssertionFailure() << "patches cover " << next << " of " << nf << " faces";

  std::vector<std::vector<std::pair<std::size_t, bool>>> cell_faces(m.cell_count);
  std::vector<std::pair<std::size_t, bool>> boundary;
  for (std::size_t f = 0; f < nf; ++f) {
    cell_faces[m.owner[f]].push_back({f, false});
    if (f < ni)
      cell_faces[m.neighbour[f]].push_back({f, true});
    else
      boundary.push_back({f, false});
  }
  for (std::size_t c = 0; c < m.cell_count; ++c) {
    if (cell_faces[c].size() < 4)
      return ::testing::AssertionFailure()
             << "cell " << c << " has " << cell_faces[c].size() << " faces";
    const std::string problem = closed_surface_problem(m, cell_faces[c]);
    if (!problem.empty()) return ::testing::AssertionFailure() << "cell " << c << ": " << problem;
    Vec3 sum{};
    double total = 0;
    for (auto [f, flip] : cell_faces[c]) {
      const Vec3 a = newell_area(m, f);
      sum += flip ? -a : a;
      total += length(a);
    }
    if (length(sum) > 1e-9 * total)
      return ::testing::AssertionFailure()
             << "cell " << c << " face areas do not sum to 0: " << length(sum) / total;
  }
  if (!boundary.empty()) {
    const std::string problem = closed_surface_problem(m, boundary);
    if (!problem.empty()) return ::testing::AssertionFailure() << "boundary: " << problem;
  }
  const auto vols = divergence_volumes(m);
  double sum = 0;
  for (std::size_t c = 0; c < vols.size(); ++c) {
    if (!(vols[c] > 0))
      return ::testing::AssertionFailure() << "cell " << c << " volume " << vols[c];
    sum += vols[c];
  }
  if (!boundary.empty() && std::fabs(sum - boundary_volume(m)) > 1e-9 * sum)
    return ::testing::AssertionFailure()
           << "cell volumes " << sum << " != boundary volume " << boundary_volume(m);
  return ::testing::AssertionSuccess();
}

}  // namespace urbanvoro::test
