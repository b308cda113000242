// OpenFOAM-compatible mesh measures (primitiveMeshFaceCentresAndAreas,
// primitiveMeshCellCentresAndVols, primitiveMeshTools::faceSkewness) and
// conformity with the refined surface. CGAL (AABB trees) stays in this file.
#include "core/quality/quality.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbanvoro {

namespace {

constexpr double kVSmall = 1e-300;
constexpr double kRootVSmall = 1e-150;
constexpr double kPi = 3.14159265358979323846;

using SK = CGAL::Simple_cartesian<double>;
using Triangle = SK::Triangle_3;
using TriIt = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<SK, TriIt>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<SK, Primitive>>;

SK::Point_3 pt(const Vec3& v) {
  return {v.x, v.y, v.z};
}

double face_skewness(const Vec3& fc, const Vec3& sf, const Vec3& c_own, const Vec3& d, double fd0,
                     const PolyMesh& mesh, std::size_t f) {
  const Vec3 cpf = fc - c_own;
  const Vec3 sv = cpf - (dot(sf, cpf) / (dot(sf, d) + kRootVSmall)) * d;
  const Vec3 sv_hat = sv / (length(sv) + kRootVSmall);
  double fd = fd0 + kRootVSmall;
  for (std::uint32_t i = mesh.face_offsets[f]; i < mesh.face_offsets[f + 1]; ++i)
    fd = std::max(fd, std::fabs(dot(sv_hat, mesh.points[mesh.face_points[i]] - fc)));
  return length(sv) / fd;
}

}  // namespace

MeshGeometry compute_geometry(const PolyMesh& mesh) {
  MeshGeometry g;
  const std::size_t nf = mesh.face_count();
  g.face_centre.resize(nf);
  g.face_area.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
    const std::uint32_t n = e - b;
    auto P = [&](std::uint32_t i) -> const Vec3& { return mesh.points[mesh.face_points[b + i]]; };
    if (n == 3) {
      g.face_centre[f] = (P(0) + P(1) + P(2)) / 3.0;
      g.face_area[f] = 0.5 * cross(P(1) - P(0), P(2) - P(0));
      continue;
    }
    Vec3 avg{};
    for (std::uint32_t i = 0; i < n; ++i) avg += P(i);
    avg = avg / double(n);
    Vec3 sum_n{}, sum_ac{};
    double sum_a = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const Vec3& p = P(i);
      const Vec3& q = P((i + 1) % n);
      const Vec3 c = p + q + avg;
      const Vec3 nn = cross(q - p, avg - p);
      const double a = length(nn);
      sum_n += nn;
      sum_a += a;
      sum_ac += a * c;
    }
    if (sum_a < kRootVSmall) {
      g.face_centre[f] = avg;
      g.face_area[f] = Vec3{};
    } else {
      g.face_centre[f] = sum_ac / (3.0 * sum_a);
      g.face_area[f] = 0.5 * sum_n;
    }
  }
  const std::size_t nc = mesh.cell_count;
  std::vector<Vec3> est(nc);
  std::vector<int> nfaces(nc, 0);
  const std::size_t ni = mesh.internal_face_count();
  for (std::size_t f = 0; f < nf; ++f) {
    est[mesh.owner[f]] += g.face_centre[f];
    ++nfaces[mesh.owner[f]];
    if (f < ni) {
      est[mesh.neighbour[f]] += g.face_centre[f];
      ++nfaces[mesh.neighbour[f]];
    }
  }
  for (std::size_t c = 0; c < nc; ++c)
    if (nfaces[c] > 0) est[c] = est[c] / double(nfaces[c]);
  g.cell_centre.assign(nc, Vec3{});
  g.cell_volume.assign(nc, 0.0);
  auto pyramid = [&](std::size_t f, std::int32_t c, double sign) {
    const double v3 = sign * dot(g.face_area[f], g.face_centre[f] - est[c]);
    g.cell_centre[c] += v3 * (0.75 * g.face_centre[f] + 0.25 * est[c]);
    g.cell_volume[c] += v3;
  };
  for (std::size_t f = 0; f < nf; ++f) {
    pyramid(f, mesh.owner[f], 1.0);
    if (f < ni) pyramid(f, mesh.neighbour[f], -1.0);
  }
  for (std::size_t c = 0; c < nc; ++c) {
    if (std::fabs(g.cell_volume[c]) > kVSmall)
      g.cell_centre[c] = g.cell_centre[c] / g.cell_volume[c];
    else
      g.cell_centre[c] = est[c];
    g.cell_volume[c] /= 3.0;
  }
  return g;
}

QualityReport measure_quality(const PolyMesh& mesh) {
  return measure_quality(mesh, compute_geometry(mesh));
}

QualityReport measure_quality(const PolyMesh& mesh, const MeshGeometry& g) {
  QualityReport q;
  const std::size_t ni = mesh.internal_face_count(), nf = mesh.face_count();
  q.non_orthogonality_deg.resize(ni);
  q.skewness.resize(nf);
  double sum = 0;
  for (std::size_t f = 0; f < ni; ++f) {
    const Vec3& co = g.cell_centre[mesh.owner[f]];
    const Vec3& cn = g.cell_centre[mesh.neighbour[f]];
    const Vec3 d = cn - co;
    const Vec3& sf = g.face_area[f];
    const double cosine = dot(d, sf) / (length(d) * length(sf) + kVSmall);
    const double deg = std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / kPi;
    q.non_orthogonality_deg[f] = deg;
    q.max_non_orthogonality_deg = std::max(q.max_non_orthogonality_deg, deg);
    sum += std::clamp(cosine, -1.0, 1.0);
    q.skewness[f] = face_skewness(g.face_centre[f], sf, co, d, 0.2 * length(d), mesh, f);
  }
  // checkMesh averages the cosines, then converts (primitiveMeshCheck.C).
  q.mean_non_orthogonality_deg =
      ni ? std::acos(std::clamp(sum / double(ni), -1.0, 1.0)) * 180.0 / kPi : 0.0;
  for (std::size_t f = ni; f < nf; ++f) {
    const Vec3& co = g.cell_centre[mesh.owner[f]];
    const Vec3& sf = g.face_area[f];
    const Vec3 cpf = g.face_centre[f] - co;
    const double cosine = dot(cpf, sf) / (length(cpf) * length(sf) + kVSmall);
    q.max_boundary_non_orthogonality_deg =
        std::max(q.max_boundary_non_orthogonality_deg,
                 std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / kPi);
    const Vec3 normal = sf / (length(sf) + kRootVSmall);
    const Vec3 d = normal * dot(normal, cpf);
    q.skewness[f] = face_skewness(g.face_centre[f], sf, co, d, 0.4 * length(d), mesh, f);
  }
  for (double s : q.skewness) q.max_skewness = std::max(q.max_skewness, s);
  q.min_cell_volume = std::numeric_limits<double>::infinity();
  q.max_cell_volume = mesh.cell_count ? -std::numeric_limits<double>::infinity() : 0.0;
  if (!mesh.cell_count) q.min_cell_volume = 0;
  for (double v : g.cell_volume) {
    q.min_cell_volume = std::min(q.min_cell_volume, v);
    q.max_cell_volume = std::max(q.max_cell_volume, v);
    q.total_volume += v;
  }
  std::vector<std::uint8_t> surface_cell(mesh.cell_count, 0);
  for (std::size_t f = ni; f < nf; ++f) surface_cell[mesh.owner[f]] = 1;
  for (std::size_t f = 0; f < ni; ++f) {
    const double a = g.cell_volume[mesh.owner[f]], b = g.cell_volume[mesh.neighbour[f]];
    if (!(a > 0 && b > 0)) continue;
    const double r = std::max(a / b, b / a);
    if (r > q.max_neighbour_volume_ratio) {
      q.max_neighbour_volume_ratio = r;
      q.max_neighbour_volume_ratio_at = g.face_centre[f];
    }
    const bool so = surface_cell[mesh.owner[f]], sn = surface_cell[mesh.neighbour[f]];
    const int surface = int(so) + int(sn);
    double& kind = surface == 2   ? q.max_neighbour_volume_ratio_surface_surface
                   : surface == 1 ? q.max_neighbour_volume_ratio_surface_interior
                                  : q.max_neighbour_volume_ratio_interior_interior;
    kind = std::max(kind, r);
    if (r > 4) {
      ++q.faces_above_neighbour_volume_ratio_4;
      if (surface == 2)
        ++q.faces_above_4_surface_surface;
      else if (surface == 0)
        ++q.faces_above_4_interior_interior;
      else if ((so && a > b) || (sn && b > a))
        ++q.faces_above_4_surface_larger;
      else
        ++q.faces_above_4_interior_larger;
    }
  }
  q.min_face_area_relative = q.min_edge_length_relative = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < nf; ++f) {
    double v = g.cell_volume[mesh.owner[f]];
    if (f < ni) v = std::min(v, g.cell_volume[mesh.neighbour[f]]);
    if (!(v > 0)) continue;
    const double h = std::cbrt(v);
    const double a = length(g.face_area[f]) / (h * h);
    q.min_face_area_relative = std::min(q.min_face_area_relative, a);
    if (a < kTinyFaceAreaRelative) ++q.tiny_faces;
    const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
    for (std::uint32_t i = b; i < e; ++i) {
      const double l = length(mesh.points[mesh.face_points[i + 1 < e ? i + 1 : b]] -
                              mesh.points[mesh.face_points[i]]);
      q.min_edge_length_relative = std::min(q.min_edge_length_relative, l / h);
    }
  }
  if (!std::isfinite(q.min_face_area_relative)) q.min_face_area_relative = 0;
  if (!std::isfinite(q.min_edge_length_relative)) q.min_edge_length_relative = 0;
  return q;
}

double enclosed_volume(const RefinedSurface& s) {
  double v = 0;
  for (const auto& t : s.triangles)
    v += dot(s.vertices[t[0]], cross(s.vertices[t[1]], s.vertices[t[2]]));
  return v / 6.0;
}

ConformityReport measure_conformity(const PolyMesh& mesh, const RefinedSurface& surface,
                                    const std::map<std::string, std::string>& mesh_patch_of) {
  ConformityReport r;
  const MeshGeometry g = compute_geometry(mesh);
  for (double v : g.cell_volume) r.mesh_volume += v;
  r.surface_volume = enclosed_volume(surface);
  r.volume_relative_error = r.surface_volume != 0 ? std::fabs(r.mesh_volume - r.surface_volume) /
                                                        std::fabs(r.surface_volume)
                                                  : std::fabs(r.mesh_volume);

  std::map<std::string, double> surface_area, mesh_area;
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const auto& tri = surface.triangles[t];
    const std::uint32_t p = t < surface.triangle_patch.size() ? surface.triangle_patch[t] : 0;
    std::string name = p < surface.patch_names.size() ? surface.patch_names[p] : "boundary";
    if (auto it = mesh_patch_of.find(name); it != mesh_patch_of.end()) name = it->second;
    const Vec3 &a = surface.vertices[tri[0]], &b = surface.vertices[tri[1]],
               &c = surface.vertices[tri[2]];
    surface_area[name] += 0.5 * length(cross(b - a, c - a));
  }
  for (const PolyMeshPatch& p : mesh.patches) {
    double a = 0;
    for (std::size_t f = p.start; f < p.start + p.size; ++f) a += length(g.face_area[f]);
    mesh_area[p.name] += a;
  }
  for (const auto& [name, a] : mesh_area) {
    const double s = surface_area.count(name) ? surface_area[name] : 0.0;
    r.patch_area_relative_error[name] = s > 0 ? std::fabs(a - s) / s : (a > 0 ? 1.0 : 0.0);
  }
  for (const auto& [name, s] : surface_area)
    if (!mesh_area.count(name)) r.patch_area_relative_error[name] = s > 0 ? 1.0 : 0.0;

  // Hausdorff distance, both ways, sampled at vertices, edge midpoints and
  // centres; closest points by AABB trees over the two triangulations.
  std::vector<Triangle> surf_tris, mesh_tris;
  BoundingBox box;
  for (const auto& t : surface.triangles) {
    surf_tris.emplace_back(pt(surface.vertices[t[0]]), pt(surface.vertices[t[1]]),
                           pt(surface.vertices[t[2]]));
  }
  for (const Vec3& v : surface.vertices) box.add(v);
  const std::size_t ni = mesh.internal_face_count();
  for (std::size_t f = ni; f < mesh.face_count(); ++f) {
    const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
    for (std::uint32_t i = b; i < e; ++i)
      mesh_tris.emplace_back(pt(g.face_centre[f]), pt(mesh.points[mesh.face_points[i]]),
                             pt(mesh.points[mesh.face_points[i + 1 < e ? i + 1 : b]]));
  }
  double h = 0;
  auto one_way = [&](const std::vector<Triangle>& from, const std::vector<Triangle>& to) {
    if (from.empty() || to.empty()) return;
    Tree tree(to.begin(), to.end());
    tree.accelerate_distance_queries();
    for (const Triangle& t : from) {
      const SK::Point_3 samples[7] = {t[0],
                                      t[1],
                                      t[2],
                                      CGAL::midpoint(t[0], t[1]),
                                      CGAL::midpoint(t[1], t[2]),
                                      CGAL::midpoint(t[2], t[0]),
                                      CGAL::centroid(t[0], t[1], t[2])};
      for (const auto& s : samples) h = std::max(h, std::sqrt(tree.squared_distance(s)));
    }
  };
  one_way(mesh_tris, surf_tris);
  one_way(surf_tris, mesh_tris);
  const double diag = box.diagonal();
  r.hausdorff_relative = diag > 0 ? h / diag : h;
  if (surf_tris.empty() != mesh_tris.empty()) r.hausdorff_relative = 1.0;
  return r;
}

}  // namespace urbanvoro
