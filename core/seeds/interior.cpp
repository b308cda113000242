// Interior sampling (thesis §4.3). CGAL (point-in-domain, kd-tree) stays here.
#include "core/seeds/interior.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/property_map.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <unordered_map>

#include "core/util/errors.h"

namespace urbanvoro {

std::vector<Vec3> vertex_normals(const RefinedSurface& surface) {
  std::vector<Vec3> normal(surface.vertices.size(), Vec3{});
  for (const auto& t : surface.triangles) {
    const Vec3 n = cross(surface.vertices[t[1]] - surface.vertices[t[0]],
                         surface.vertices[t[2]] - surface.vertices[t[0]]);
    for (int i = 0; i < 3; ++i) normal[t[i]] += n;
  }
  return normal;
}

namespace {

std::vector<double> vertex_spacing(const RefinedSurface& surface) {
  const std::size_t nv = surface.vertices.size();
  std::vector<double> hv(nv, 0.0);
  std::vector<int> deg(nv, 0);
  for (const auto& t : surface.triangles)
    for (int i = 0; i < 3; ++i) {
      const double l = distance(surface.vertices[t[i]], surface.vertices[t[(i + 1) % 3]]);
      hv[t[i]] += l, hv[t[(i + 1) % 3]] += l;
      ++deg[t[i]], ++deg[t[(i + 1) % 3]];
    }
  for (std::size_t v = 0; v < nv; ++v) hv[v] = deg[v] ? hv[v] / deg[v] : 0.0;
  return hv;
}

}  // namespace

std::vector<double> seed_surface_spacing(const RefinedSurface& surface,
                                         const std::vector<SeedPair>& seeds) {
  const std::vector<double> hv = vertex_spacing(surface);
  std::vector<double> hs;
  hs.reserve(seeds.size());
  for (const SeedPair& sp : seeds) {
    if (sp.triangle >= surface.triangles.size()) {
      hs.push_back(0.0);
      continue;
    }
    const auto& t = surface.triangles[sp.triangle];
    hs.push_back((hv[t[0]] + hv[t[1]] + hv[t[2]]) / 3.0);
  }
  return hs;
}

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

Point to_point(const Vec3& v) {
  return {v.x, v.y, v.z};
}

/// The straightforward form of RadiusGrid below (std::unordered_map per
/// level, all 27 cells per level), kept for InteriorTuning::
/// reference_evaluation: it answers every query the same as RadiusGrid (a
/// boolean of exact distance comparisons over the same items), which
/// seeds_interior_exact_test checks site for site.
class ReferenceRadiusGrid {
 public:
  explicit ReferenceRadiusGrid(double base) : base_(base > 0 ? base : 1.0) {}

  void add(const Vec3& p, double radius) {
    int l = 0;
    while (base_ * std::ldexp(1.0, l) < radius && l < 62) ++l;
    if (static_cast<int>(levels_.size()) <= l) levels_.resize(l + 1);
    Level& lv = levels_[l];
    lv.cell = base_ * std::ldexp(1.0, l);
    const std::uint32_t id = static_cast<std::uint32_t>(points_.size());
    points_.push_back(p);
    radius_.push_back(radius);
    const std::uint64_t key = key_of(p, lv.cell, 0, 0, 0);
    auto [it, fresh] = lv.head.emplace(key, id);
    next_.push_back(fresh ? kEnd : it->second);
    if (!fresh) it->second = id;
  }

  /// Is some item other than `skip` (its index in insertion order) within
  /// min(its radius, limit) of x?
  bool conflicts(const Vec3& x, double limit, std::uint32_t skip = kEnd) const {
    for (const Level& lv : levels_) {
      if (lv.head.empty()) continue;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = lv.head.find(key_of(x, lv.cell, dx, dy, dz));
            if (it == lv.head.end()) continue;
            for (std::uint32_t i = it->second; i != kEnd; i = next_[i]) {
              const double r = std::min(radius_[i], limit);
              if (i != skip && squared_distance(x, points_[i]) < r * r) return true;
            }
          }
    }
    return false;
  }

 private:
  static constexpr std::uint32_t kEnd = 0xffffffffu;
  struct Level {
    double cell = 1;
    std::unordered_map<std::uint64_t, std::uint32_t> head;
  };
  // Hash collisions only merge buckets; distances are always checked.
  static std::uint64_t key_of(const Vec3& p, double cell, int dx, int dy, int dz) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x / cell)) + dx;
    const auto iy = static_cast<std::int64_t>(std::floor(p.y / cell)) + dy;
    const auto iz = static_cast<std::int64_t>(std::floor(p.z / cell)) + dz;
    return static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ull ^
           static_cast<std::uint64_t>(iy) * 0xC2B2AE3D27D4EB4Full ^
           static_cast<std::uint64_t>(iz) * 0x165667B19E3779F9ull;
  }
  double base_;
  std::vector<Level> levels_;
  std::vector<Vec3> points_;
  std::vector<double> radius_;
  std::vector<std::uint32_t> next_;
};

/// Points with an influence radius, bucketed per power-of-two radius level
/// so a query touches at most 27 cells per level whatever the spread of radii
/// (the spacing varies by orders of magnitude between surface and far field).
/// The hot path of interior sampling (every dart asks it twice), so: per
/// level only the cells that an item of that level can reach from the query
/// (its largest radius, capped by `limit`) are visited, and the cells are
/// stored in bricks of 4×4×4 found by one flat open-addressing table, so a
/// query's cells cost one or a few probes per level, not one hash lookup
/// each (ReferenceRadiusGrid's std::unordered_map: 27 lookups on each of 9
/// levels per query on a Delft crop, most of the seeds stage). The items
/// compared are a superset of those that can conflict, so every answer is
/// the reference's.
class RadiusGrid {
 public:
  explicit RadiusGrid(double base) : base_(base > 0 ? base : 1.0) {}

  void add(const Vec3& p, double radius) {
    int l = 0;
    while (base_ * std::ldexp(1.0, l) < radius && l < 62) ++l;
    if (static_cast<int>(levels_.size()) <= l) levels_.resize(l + 1);
    Level& lv = levels_[l];
    lv.cell = base_ * std::ldexp(1.0, l);
    // NaN radii never conflict (d² < NaN is false) and are ignored by max; a
    // negative one conflicts within its absolute value (r·r below): such a
    // level is searched in all 27 cells, as the reference does.
    if (radius > lv.max_radius) lv.max_radius = radius;
    if (radius < 0) lv.negative = true;
    const std::uint32_t id = static_cast<std::uint32_t>(points_.size());
    points_.push_back(p);
    radius_.push_back(radius);
    const std::int64_t c[3] = {cell_of(p.x, lv.cell), cell_of(p.y, lv.cell), cell_of(p.z, lv.cell)};
    std::uint32_t& head = lv.brick_for(c[0] >> 2, c[1] >> 2, c[2] >> 2)[in_brick(c[0], c[1], c[2])];
    next_.push_back(head);
    head = id;
  }

  /// Is some item other than `skip` (its index in insertion order) within
  /// min(its radius, limit) of x?
  bool conflicts(const Vec3& x, double limit, std::uint32_t skip = kEnd) const {
    // Levels from the one a site of radius `limit` joins outwards: a dart
    // too close to a site is mostly too close to one of its own spacing, so
    // the search usually ends at the first level (any order gives the same
    // answer).
    const int nl = static_cast<int>(levels_.size());
    int first = 0;
    while (first + 1 < nl && base_ * std::ldexp(1.0, first) < limit) ++first;
    for (int step = 0; step < 2 * nl; ++step) {
      const int l = step % 2 == 0 ? first + step / 2 : first - (step + 1) / 2;
      if (l < 0 || l >= nl) continue;
      const Level& lv = levels_[l];
      if (lv.bricks.empty()) continue;
      // No item of this level counts farther than `reach` (std::min as in
      // the item test below, so a NaN limit means the radii, as there).
      const bool all = lv.negative || limit < 0;
      const double reach = std::min(lv.max_radius, limit);
      if (!all && !(reach > 0)) continue;
      const double reach2 = all ? std::numeric_limits<double>::infinity() : reach * reach;
      // Per axis the neighbour cells within reach, with the squared gap from
      // x to each. The gaps are shrunk by far more than the rounding of
      // p / cell can move a point across a cell side, so no cell holding a
      // conflicting item is skipped.
      std::int64_t cell[3][3];
      double gap2[3][3];
      int n[3];
      const double xs[3] = {x.x, x.y, x.z};
      for (int a = 0; a < 3; ++a) {
        const double u = xs[a] / lv.cell, f = std::floor(u);
        const double slack = 1e-9 * (std::abs(u) + 1.0);
        const std::int64_t c = static_cast<std::int64_t>(f);
        const double lo = std::max(0.0, u - f - slack) * lv.cell,
                     hi = std::max(0.0, f + 1.0 - u - slack) * lv.cell;
        n[a] = 0;
        if (lo * lo < reach2) cell[a][n[a]] = c - 1, gap2[a][n[a]++] = lo * lo;
        cell[a][n[a]] = c, gap2[a][n[a]++] = 0.0;
        if (hi * hi < reach2) cell[a][n[a]] = c + 1, gap2[a][n[a]++] = hi * hi;
      }
      // The cells' bricks: at most two per axis (three consecutive cells).
      for (int bi = 0; bi < n[0];) {
        const std::int64_t bx = cell[0][bi] >> 2;
        int bi_end = bi;
        while (bi_end < n[0] && (cell[0][bi_end] >> 2) == bx) ++bi_end;
        for (int bj = 0; bj < n[1];) {
          const std::int64_t by = cell[1][bj] >> 2;
          int bj_end = bj;
          while (bj_end < n[1] && (cell[1][bj_end] >> 2) == by) ++bj_end;
          for (int bk = 0; bk < n[2];) {
            const std::int64_t bz = cell[2][bk] >> 2;
            int bk_end = bk;
            while (bk_end < n[2] && (cell[2][bk_end] >> 2) == bz) ++bk_end;
            if (const std::uint32_t* brick = lv.find_brick(bx, by, bz))
              for (int i = bi; i < bi_end; ++i)
                for (int j = bj; j < bj_end; ++j) {
                  const double gxy = gap2[0][i] + gap2[1][j];
                  if (!(gxy < reach2)) continue;
                  for (int k = bk; k < bk_end; ++k) {
                    if (!(gxy + gap2[2][k] < reach2)) continue;
                    for (std::uint32_t it = brick[in_brick(cell[0][i], cell[1][j], cell[2][k])];
                         it != kEnd; it = next_[it]) {
                      const double r = std::min(radius_[it], limit);
                      if (it != skip && squared_distance(x, points_[it]) < r * r) return true;
                    }
                  }
                }
            bk = bk_end;
          }
          bj = bj_end;
        }
        bi = bi_end;
      }
    }
    return false;
  }

 private:
  static constexpr std::uint32_t kEnd = 0xffffffffu;
  using Brick = std::array<std::uint32_t, 64>;  // first item per cell, kEnd = none
  struct Level {
    double cell = 1;
    double max_radius = 0;
    bool negative = false;
    struct Slot {
      std::int64_t b[3] = {0, 0, 0};  // brick coordinates
      std::uint32_t brick = kEnd;     // index in `bricks`, kEnd = empty slot
    };
    std::vector<Slot> slots;  // open addressing, linear probing, load ≤ 1/2
    std::vector<Brick> bricks;
    std::size_t mask = 0;

    std::size_t slot(std::int64_t bx, std::int64_t by, std::int64_t bz) const {
      std::uint64_t h = static_cast<std::uint64_t>(bx) * 0x9E3779B97F4A7C15ull ^
                        static_cast<std::uint64_t>(by) * 0xC2B2AE3D27D4EB4Full ^
                        static_cast<std::uint64_t>(bz) * 0x165667B19E3779F9ull;
      h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
      h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
      std::size_t s = static_cast<std::size_t>(h ^ (h >> 31)) & mask;
      while (slots[s].brick != kEnd &&
             (slots[s].b[0] != bx || slots[s].b[1] != by || slots[s].b[2] != bz))
        s = (s + 1) & mask;
      return s;
    }
    const std::uint32_t* find_brick(std::int64_t bx, std::int64_t by, std::int64_t bz) const {
      const std::uint32_t b = slots[slot(bx, by, bz)].brick;
      return b == kEnd ? nullptr : bricks[b].data();
    }
    Brick& brick_for(std::int64_t bx, std::int64_t by, std::int64_t bz) {
      if (2 * (bricks.size() + 1) > slots.size()) {
        std::vector<Slot> old(slots.empty() ? 64 : 2 * slots.size());
        old.swap(slots);
        mask = slots.size() - 1;
        for (const Slot& o : old)
          if (o.brick != kEnd) slots[slot(o.b[0], o.b[1], o.b[2])] = o;
      }
      Slot& s = slots[slot(bx, by, bz)];
      if (s.brick == kEnd) {
        s = Slot{{bx, by, bz}, static_cast<std::uint32_t>(bricks.size())};
        bricks.emplace_back();
        bricks.back().fill(kEnd);
      }
      return bricks[s.brick];
    }
  };
  static std::int64_t cell_of(double v, double cell) {
    return static_cast<std::int64_t>(std::floor(v / cell));
  }
  static int in_brick(std::int64_t cx, std::int64_t cy, std::int64_t cz) {
    return static_cast<int>((cx & 3) | ((cy & 3) << 2) | ((cz & 3) << 4));
  }
  double base_;
  std::vector<Level> levels_;
  std::vector<Vec3> points_;
  std::vector<double> radius_;
  std::vector<std::uint32_t> next_;
};

/// h(x) = min(H, min_s h_s + g·|x − s|): a Lipschitz sizing field grown
/// from the spacing of the surface cells (the lower envelope over the k
/// nearest sources). The sources are the inside seeds — the first interior
/// cells border theirs, so their size is what the interior must match.
class SizingField {
 public:
  SizingField(const std::vector<Vec3>& sources, const std::vector<double>& hs, double far,
              double gradient)
      : far_(far), gradient_(gradient) {
    std::vector<std::tuple<Point, double>> pts;
    pts.reserve(sources.size());
    for (std::size_t i = 0; i < sources.size(); ++i) pts.emplace_back(to_point(sources[i]), hs[i]);
    tree_.insert(pts.begin(), pts.end());
    tree_.build();  // now, not at the first query: evaluate() queries from several threads
  }
  /// h at each of `xs` (where `wanted`, when given, is nonzero), in
  /// parallel: h is a pure function of the point, and CGAL's built kd-tree
  /// answers concurrent queries (the config's thread count applies).
  void evaluate(const std::vector<Vec3>& xs, std::vector<double>& out,
                const std::vector<std::uint8_t>* wanted = nullptr) const {
    out.resize(xs.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, xs.size(), 1024), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        out[i] = !wanted || (*wanted)[i] ? (*this)(xs[i]) : 0.0;
    });
  }
  double operator()(const Vec3& x) const {
    Search search(tree_, to_point(x), 8, 0, true, Distance(), true);
    double h = far_;
    for (auto it = search.begin(); it != search.end(); ++it)
      h = std::min(h, std::get<1>(it->first) + gradient_ * std::sqrt(it->second));
    return h;
  }

 private:
  using Traits =
      CGAL::Search_traits_adapter<std::tuple<Point, double>,
                                  CGAL::Nth_of_tuple_property_map<0, std::tuple<Point, double>>,
                                  CGAL::Search_traits_3<K>>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;
  using Distance = typename Search::Distance;
  typename Search::Tree tree_;
  double far_, gradient_;
};

struct Leaf {
  Vec3 lo;
  double size, h;
};

/// The refined surface as a CGAL mesh for the exact point-in-domain test.
Mesh domain_mesh(const RefinedSurface& surface) {
  Mesh mesh;
  std::vector<Mesh::Vertex_index> vi;
  vi.reserve(surface.vertices.size());
  for (const Vec3& p : surface.vertices) vi.push_back(mesh.add_vertex(to_point(p)));
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const auto& tri = surface.triangles[t];
    if (mesh.add_face(vi[tri[0]], vi[tri[1]], vi[tri[2]]) == Mesh::null_face())
      throw CaseError("interior", "refined surface triangle " + std::to_string(t) +
                                      " is non-manifold; cannot tell inside from outside");
  }
  return mesh;
}

/// Area-weighted outward vertex normals (not normalised).

/// v's vertex site p_v − r_v·n_v (see interior.h), if it lies in the domain
/// and outside every other sphere (`spheres` holds them, margin included,
/// in vertex order).
template <class Grid, class Side>
bool vertex_site_of(const RefinedSurface& surface, std::size_t v, const Vec3& normal,
                    const Grid& spheres, const Side& side, const BoundingBox& box, Vec3& x) {
  const double len = length(normal);
  if (!(len > 0) || !(surface.radius[v] > 0)) return false;
  x = surface.vertices[v] - normal * (surface.radius[v] / len);
  return is_finite(x) && x.x > box.min.x && x.y > box.min.y && x.z > box.min.z && x.x < box.max.x &&
         x.y < box.max.y && x.z < box.max.z &&
         !spheres.conflicts(x, std::numeric_limits<double>::infinity(),
                            static_cast<std::uint32_t>(v)) &&
         side(to_point(x)) == CGAL::ON_BOUNDED_SIDE;
}

/// sample_interior with the exclusion grids of type Grid (RadiusGrid, or
/// ReferenceRadiusGrid for the reference evaluation).
template <class Grid>
std::vector<Vec3> sample_interior_with(const RefinedSurface& surface,
                                       const std::vector<SeedPair>& seeds,
                                       const InteriorParams& params, std::uint64_t random_seed,
                                       const InteriorTuning& tuning, InteriorStats* stats_out,
                                       const std::function<void(double)>& progress,
                                       std::vector<std::int32_t>* site_vertex) {
  const bool reference = tuning.reference_evaluation;
  InteriorStats st;
  if (site_vertex) site_vertex->clear();
  if (surface.triangles.empty() || surface.vertices.empty())
    throw CaseError("interior", "the refined surface is empty; nothing to fill");
  if (surface.radius.size() != surface.vertices.size())
    throw CaseError("interior", "the refined surface has no sphere radius per vertex");
  if (!(params.spacing >= 0) || !std::isfinite(params.spacing))
    throw CaseError("interior.spacing", "must be a finite number >= 0 (0 = automatic)");
  if (!(params.density >= 0) || !std::isfinite(params.density))
    throw CaseError("interior.density", "must be a finite number >= 0 (0 = automatic)");
  if (!(params.growth > 1.0) || params.growth > 4.0)
    throw CaseError("interior.growth",
                    "must lie in (1, 4]; 1.5 grows cell sizes by half per layer");
  if (params.method == InteriorMethod::graded &&
      (params.graded_iterations < 1 || params.graded_iterations > 64))
    throw CaseError("interior.graded_iterations", "must lie in [1, 64]");

  // Surface spacing h_v: mean incident edge length.
  const std::size_t nv = surface.vertices.size();
  const std::vector<double> hv = vertex_spacing(surface);
  BoundingBox box;
  for (const Vec3& p : surface.vertices) box.add(p);
  const Vec3 ext = box.extent();
  const double volume_bbox = ext.x * ext.y * ext.z;
  std::vector<double> sorted_h(hv);
  std::sort(sorted_h.begin(), sorted_h.end());
  const double h_median = sorted_h[sorted_h.size() / 2];
  st.surface_spacing_min = sorted_h.front();
  if (!(h_median > 0)) throw CaseError("interior", "the refined surface has zero-length edges");

  // The coarsest spacing the surface was refined to: the edge of an
  // equilateral triangle as large as its largest triangle (refinement stops
  // at the patches' max_triangle_area, so this follows the domain's sizing).
  double largest_area = 0;
  for (const auto& t : surface.triangles)
    largest_area = std::max(largest_area,
                            0.5 * length(cross(surface.vertices[t[1]] - surface.vertices[t[0]],
                                               surface.vertices[t[2]] - surface.vertices[t[0]])));
  const double h_coarse = std::sqrt(4.0 / std::sqrt(3.0) * largest_area);
  double far = params.spacing;
  if (far == 0) {
    // Automatic: a few surface cells wide, or the coarsest surface spacing
    // where that is larger, at most a quarter of the smallest extent, and no
    // more sites than max_sites/4 in the far field. Why the coarsest spacing:
    // on a city the buildings' fine triangles outnumber the terrain's and
    // the top's, so 6·median followed the buildings (Delft LoD1.2: 1.13 m,
    // 2.76 M lattice sites in a 250 × 215 × 100 m box, where its top and
    // sides were refined to 13.8 m triangles); on all 14 e2e_mesh surfaces
    // 6·median is the larger (by 1.8× on two_buildings to 5.4× on
    // cube-meshed), so their meshes are unchanged.
    far = std::min(std::max(6.0 * h_median, h_coarse), 0.25 * std::min({ext.x, ext.y, ext.z}));
    far = std::max({far, h_median, std::cbrt(4.0 * volume_bbox / double(tuning.max_sites))});
  } else if (volume_bbox / (far * far * far) > double(tuning.max_sites)) {
    throw CaseError("interior.spacing", "spacing " + std::to_string(far) + " would make about " +
                                            std::to_string(volume_bbox / (far * far * far)) +
                                            " interior sites; use a larger spacing");
  }
  // Slope of the sizing field. Measured on the icosphere samples
  // (voronoi_interior_test): 0.6·(growth − 1) keeps face-neighbour volume
  // ratios under 4 with the default growth 1.5; the full (growth − 1) gave
  // 5–7, because dart-thrown cells vary in volume by ~3 even at constant h.
  const double gradient = 0.6 * (params.growth - 1.0);
  st.far_spacing = far;
  st.gradient = gradient;
  double random_spacing = far;
  if (params.method == InteriorMethod::random) {
    const double density = params.density > 0 ? params.density : 1.0 / (far * far * far);
    if (density * volume_bbox > double(tuning.max_sites))
      throw CaseError("interior.density", "density " + std::to_string(density) + " would draw " +
                                              std::to_string(density * volume_bbox) +
                                              " points; use a smaller density");
    random_spacing = std::cbrt(1.0 / density);
  }
  std::vector<Vec3> sources;
  std::vector<double> hs;
  for (const SeedPair& sp : seeds) {
    if (sp.triangle >= surface.triangles.size())
      throw CaseError("interior", "a seed pair names triangle " + std::to_string(sp.triangle) +
                                      " beyond the refined surface");
    const auto& t = surface.triangles[sp.triangle];
    sources.push_back(sp.inside);
    hs.push_back(tuning.seed_spacing.size() == seeds.size()
                     ? tuning.seed_spacing[hs.size()]
                     : (hv[t[0]] + hv[t[1]] + hv[t[2]]) / 3.0);
  }
  if (sources.empty()) sources = surface.vertices, hs = hv;
  const SizingField h_at(sources, hs, far, gradient);

  // Point-in-domain: exact side-of-mesh test on the refined surface.
  const Mesh mesh = domain_mesh(surface);
  const CGAL::Side_of_triangle_mesh<Mesh, K> side(mesh);

  // Exclusion: spheres (with margin) and sites placed so far (seeds first).
  Grid spheres(st.surface_spacing_min > 0 ? st.surface_spacing_min : h_median);
  for (std::size_t v = 0; v < nv; ++v)
    spheres.add(surface.vertices[v], (1.0 + tuning.sphere_margin) * surface.radius[v]);
  Grid placed(tuning.min_spacing_fraction *
              (st.surface_spacing_min > 0 ? st.surface_spacing_min : h_median));
  {
    std::vector<double> seed_h;
    if (!reference) {
      std::vector<Vec3> xs;
      xs.reserve(2 * seeds.size());
      for (const SeedPair& s : seeds) xs.push_back(s.inside), xs.push_back(s.outside);
      h_at.evaluate(xs, seed_h);
    }
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      const SeedPair& s = seeds[i];
      placed.add(s.inside,
                 tuning.surface_spacing_fraction * (reference ? h_at(s.inside) : seed_h[2 * i]));
      placed.add(s.outside, tuning.surface_spacing_fraction *
                                (reference ? h_at(s.outside) : seed_h[2 * i + 1]));
    }
  }

  std::vector<Vec3> out;
  // Vertex sites first (see interior.h): the sampled sites keep their
  // spacing from them as from the seeds.
  if (tuning.vertex_sites) {
    const std::vector<Vec3> normal = vertex_normals(surface);
    for (std::size_t v = 0; v < nv; ++v) {
      Vec3 x;
      if (!vertex_site_of(surface, v, normal[v], spheres, side, box, x)) {
        ++st.vertex_sites_rejected;
        continue;
      }
      placed.add(x, tuning.surface_spacing_fraction * h_at(x));
      out.push_back(x);
      if (site_vertex) site_vertex->push_back(static_cast<std::int32_t>(v));
      ++st.vertex_sites;
    }
  }
  std::mt19937_64 rng(random_seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // `spacing_at()` is the candidate's local spacing; it is a pure function
  // of the candidate, so evaluating it only once the box test has passed (a
  // k-nearest-neighbour search, thesis §4.3.2's sizing field) changes no
  // outcome. The reference evaluation computes it first, as before.
  auto try_add = [&](const Vec3& x, auto&& spacing_at) {
    ++st.candidates;
    double spacing = reference ? spacing_at() : 0.0;
    // Cheapest test first: the exact side-of-mesh query is the costly one.
    if (x.x <= box.min.x || x.y <= box.min.y || x.z <= box.min.z || x.x >= box.max.x ||
        x.y >= box.max.y || x.z >= box.max.z) {
      ++st.rejected_outside_domain;
      return false;
    }
    if (!reference) spacing = spacing_at();
    const double r = tuning.min_spacing_fraction * spacing;
    if (placed.conflicts(x, r)) {
      ++st.rejected_too_close;
      return false;
    }
    if (spheres.conflicts(x, std::numeric_limits<double>::infinity())) {
      ++st.rejected_in_sphere;
      return false;
    }
    if (side(to_point(x)) != CGAL::ON_BOUNDED_SIDE) {
      ++st.rejected_outside_domain;
      return false;
    }
    if (out.size() >= tuning.max_sites)
      throw CaseError("interior", "more than " + std::to_string(tuning.max_sites) +
                                      " interior sites; use a larger interior.spacing");
    placed.add(x, r);
    out.push_back(x);
    if (site_vertex) site_vertex->push_back(-1);
    return true;
  };

  if (params.method == InteriorMethod::random) {
    // §4.3.1: N = ρ·V_bbox uniform draws; the domain test removes the rest.
    const auto n =
        static_cast<std::size_t>(std::llround(volume_bbox / std::pow(random_spacing, 3)));
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 x{box.min.x + unit(rng) * ext.x, box.min.y + unit(rng) * ext.y,
                   box.min.z + unit(rng) * ext.z};
      if (try_add(x, [&] { return std::min(random_spacing, h_at(x)); })) ++st.transition_sites;
      if (progress && (i & 0xffff) == 0) progress(double(i) / double(n));
    }
    if (stats_out) *stats_out = st;
    return out;
  }

  // Octree leaves whose size matches the sizing field (size ≤ h(centre)),
  // in depth-first order (children 0..7).
  const double side_len = std::max({ext.x, ext.y, ext.z});
  auto octree_depth_first = [&] {
    std::vector<Leaf> leaves;
    std::vector<Leaf> stack{{box.min, side_len, 0.0}};
    while (!stack.empty()) {
      Leaf c = stack.back();
      stack.pop_back();
      if (c.lo.x >= box.max.x || c.lo.y >= box.max.y || c.lo.z >= box.max.z) continue;
      const Vec3 centre = c.lo + Vec3{0.5, 0.5, 0.5} * c.size;
      c.h = h_at(centre);
      if (c.size <= c.h || c.size < 0.5 * st.surface_spacing_min) {
        leaves.push_back(c);
        continue;
      }
      const double half = 0.5 * c.size;
      for (int k = 7; k >= 0; --k)
        stack.push_back(
            {c.lo + Vec3{double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)} * half, half,
             0.0});
      if (leaves.size() + stack.size() > 8 * tuning.max_sites)
        throw CaseError("interior",
                        "the sizing field needs too many cells; use a larger interior.spacing");
    }
    return leaves;
  };
  // The same octree, its top levels first (breadth-first, a few hundred
  // cells), then the subtrees below them depth-first in parallel, each into
  // its own list, read out in depth-first order: the same cells, h values
  // and order, with no more memory than the leaves. The depth-first walk
  // holds leaves and pending cells, never more than the whole tree, so it
  // cannot have refused a tree of at most 8·max_sites cells; a larger one is
  // left to it, to refuse or not exactly as it does.
  auto octree_parallel = [&](std::vector<Leaf>& leaves) {
    const std::size_t cap = 8 * tuning.max_sites;
    auto outside = [&](const Leaf& c) {
      return c.lo.x >= box.max.x || c.lo.y >= box.max.y || c.lo.z >= box.max.z;
    };
    auto evaluate = [&](Leaf& c) {  // true: c is a leaf
      c.h = h_at(c.lo + Vec3{0.5, 0.5, 0.5} * c.size);
      return c.size <= c.h || c.size < 0.5 * st.surface_spacing_min;
    };
    auto child = [](const Leaf& c, int k) {
      const double half = 0.5 * c.size;
      return Leaf{c.lo + Vec3{double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)} * half,
                  half, 0.0};
    };
    struct Top {
      Leaf c;
      std::uint32_t first_child = 0;  // 0: a leaf, or (subtree >= 0) a subtree's root
      std::int32_t subtree = -1;
    };
    std::vector<Top> top{{{box.min, side_len, 0.0}}};
    std::vector<std::uint32_t> frontier{0}, roots;
    std::size_t cells = 1;
    while (!frontier.empty()) {
      if (frontier.size() >= 512) {
        roots = frontier;
        break;
      }
      std::vector<std::uint32_t> next;
      for (const std::uint32_t i : frontier) {
        if (outside(top[i].c) || evaluate(top[i].c)) continue;
        top[i].first_child = static_cast<std::uint32_t>(top.size());
        for (int k = 0; k < 8; ++k) {
          next.push_back(static_cast<std::uint32_t>(top.size()));
          top.push_back({child(top[i].c, k)});
        }
        cells += 8;
      }
      frontier.swap(next);
    }
    std::vector<std::vector<Leaf>> below(roots.size());
    std::vector<std::size_t> below_cells(roots.size(), 0);
    std::atomic<bool> too_many{false};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, roots.size(), 1), [&](const auto& r) {
      for (std::size_t j = r.begin(); j != r.end(); ++j) {
        top[roots[j]].subtree = static_cast<std::int32_t>(j);
        std::vector<Leaf> stack{top[roots[j]].c};
        while (!stack.empty() && !too_many) {
          Leaf c = stack.back();
          stack.pop_back();
          if (outside(c)) continue;
          if (evaluate(c)) {
            below[j].push_back(c);
            continue;
          }
          for (int k = 7; k >= 0; --k) stack.push_back(child(c, k));
          if ((below_cells[j] += 8) > cap) too_many = true;
        }
      }
    });
    for (const std::size_t n : below_cells) cells += n;
    if (too_many || cells > cap) return false;
    std::vector<std::uint32_t> stack{0};
    while (!stack.empty()) {
      const Top& t = top[stack.back()];
      stack.pop_back();
      if (t.subtree >= 0) {
        leaves.insert(leaves.end(), below[t.subtree].begin(), below[t.subtree].end());
      } else if (t.first_child != 0) {
        for (int k = 7; k >= 0; --k) stack.push_back(t.first_child + k);
      } else if (!outside(t.c)) {
        leaves.push_back(t.c);
      }
    }
    return true;
  };
  std::vector<Leaf> leaves;
  if (reference || !octree_parallel(leaves)) {
    leaves.clear();
    leaves = octree_depth_first();
  }
  // §4.3.2: iterations from coarse to fine — a shrinking distance band, so
  // each band's sites are placed before the denser ones nearer the surface.
  const int bands = params.method == InteriorMethod::graded ? params.graded_iterations : 64;
  const double h_floor =
      params.method == InteriorMethod::graded ? far / std::pow(params.growth, bands) : 0.0;
  auto band_of = [&](double h) {
    return std::min(bands,
                    static_cast<int>(std::floor(std::log(far / h) / std::log(params.growth))));
  };
  std::stable_sort(leaves.begin(), leaves.end(),
                   [&](const Leaf& a, const Leaf& b) { return band_of(a.h) < band_of(b.h); });
  const bool lattice = params.method == InteriorMethod::lattice;
  // The darts do not depend on what became of earlier ones (the generator
  // is drawn from the same way whatever the outcome), so the fast path
  // draws a batch of them, evaluates their sizing field in parallel (those
  // inside the box, which are the ones try_add asks), then places them in
  // order; the reference evaluates each when try_add asks.
  std::vector<Vec3> darts;
  std::vector<double> dart_h;
  std::vector<std::uint8_t> in_box;
  auto place_darts = [&] {
    in_box.resize(darts.size());
    for (std::size_t i = 0; i < darts.size(); ++i) {
      const Vec3& x = darts[i];
      // try_add's box test, negated as written there.
      in_box[i] = !(x.x <= box.min.x || x.y <= box.min.y || x.z <= box.min.z || x.x >= box.max.x ||
                    x.y >= box.max.y || x.z >= box.max.z);
    }
    h_at.evaluate(darts, dart_h, &in_box);
    for (std::size_t i = 0; i < darts.size(); ++i)
      if (try_add(darts[i], [&] { return std::max(dart_h[i], h_floor); })) ++st.transition_sites;
    darts.clear();
  };
  for (std::size_t li = 0; li < leaves.size(); ++li) {
    const Leaf& c = leaves[li];
    if (progress && (li & 0xfff) == 0) progress(0.8 * double(li) / double(leaves.size()));
    // The lattice fills what the transition does not reach (§4.3.3).
    if (lattice && c.h >= 0.999 * far) continue;
    const double h = std::max(c.h, h_floor);
    // Dart throwing: enough tries per leaf to reach near-maximal density
    // for the exclusion radius fraction·h.
    const double ratio = c.size / (tuning.min_spacing_fraction * h);
    const int tries = std::max(1, static_cast<int>(std::ceil(6.0 * ratio * ratio * ratio)));
    for (int t = 0; t < tries; ++t) {
      const Vec3 x = c.lo + Vec3{unit(rng), unit(rng), unit(rng)} * c.size;
      if (reference) {
        if (try_add(x, [&] { return std::max(h_at(x), h_floor); })) ++st.transition_sites;
      } else {
        darts.push_back(x);
        if (darts.size() >= (1u << 16)) place_darts();
      }
    }
  }
  if (!darts.empty()) place_darts();
  if (lattice) {
    const auto nx = static_cast<long>(std::floor(ext.x / far)),
               ny = static_cast<long>(std::floor(ext.y / far)),
               nz = static_cast<long>(std::floor(ext.z / far));
    // Centred in the box so the lattice keeps its distance from the sides.
    Vec3 o = box.min +
             0.5 * Vec3{ext.x - (nx - 1) * far, ext.y - (ny - 1) * far, ext.z - (nz - 1) * far};
    // Exactly regular in floating point: step and origin on the grid of
    // 2^(e−24) (far = f·2^e), so o + i·step is exact and every lattice cube's
    // eight corners are exactly cospherical. Rounded lattice points were
    // merely nearly so: the exact merge of circumcentres (build_voronoi rule
    // b) missed them and left faces of zero area (plc/u.off, issue 4).
    int e = 0;
    std::frexp(far, &e);
    const double q = std::ldexp(1.0, e - 24);
    const double step = std::round(far / q) * q;
    o = Vec3{std::round(o.x / q) * q, std::round(o.y / q) * q, std::round(o.z / q) * q};
    for (long i = 0; i < nx; ++i) {
      if (progress) progress(0.8 + 0.2 * double(i) / double(nx));
      for (long j = 0; j < ny; ++j)
        for (long k = 0; k < nz; ++k)
          if (try_add(o + Vec3{double(i) * step, double(j) * step, double(k) * step},
                      [&] { return far; }))
            ++st.lattice_sites;
    }
  }
  if (progress) progress(1.0);
  if (stats_out) *stats_out = st;
  return out;
}

}  // namespace

std::vector<Vec3> sample_interior(const RefinedSurface& surface, const std::vector<SeedPair>& seeds,
                                  const InteriorParams& params, std::uint64_t random_seed,
                                  const InteriorTuning& tuning, InteriorStats* stats_out,
                                  const std::function<void(double)>& progress,
                                  std::vector<std::int32_t>* site_vertex) {
  return tuning.reference_evaluation
             ? sample_interior_with<ReferenceRadiusGrid>(surface, seeds, params, random_seed,
                                                         tuning, stats_out, progress, site_vertex)
             : sample_interior_with<RadiusGrid>(surface, seeds, params, random_seed, tuning,
                                                stats_out, progress, site_vertex);
}

std::vector<std::uint8_t> outside_spheres(const RefinedSurface& surface,
                                          const std::vector<Vec3>& candidates,
                                          double sphere_margin) {
  std::vector<std::uint8_t> out(candidates.size(), 1);
  if (surface.vertices.empty() || candidates.empty()) return out;
  double base = std::numeric_limits<double>::infinity();
  for (double r : surface.radius)
    if (r > 0) base = std::min(base, r);
  RadiusGrid spheres(std::isfinite(base) ? base : 1.0);
  for (std::size_t v = 0; v < surface.vertices.size() && v < surface.radius.size(); ++v)
    spheres.add(surface.vertices[v], (1.0 + sphere_margin) * surface.radius[v]);
  for (std::size_t i = 0; i < candidates.size(); ++i)
    out[i] = is_finite(candidates[i]) &&
             !spheres.conflicts(candidates[i], std::numeric_limits<double>::infinity());
  return out;
}

namespace {

double smallest_radius(const RefinedSurface& surface) {
  double base = std::numeric_limits<double>::infinity();
  for (double r : surface.radius)
    if (r > 0) base = std::min(base, r);
  return std::isfinite(base) ? base : 1.0;
}

/// What a vertex site is tested against (the spheres with the margin, the
/// box, the domain's inside test), built once per call and shared by
/// vertex_sites() and directed_vertex_sites() so both accept the same points.
struct VertexSiteTest {
  VertexSiteTest(const RefinedSurface& s, double sphere_margin)
      : surface(s), spheres(smallest_radius(s)), mesh(domain_mesh(s)), side(mesh) {
    for (std::size_t v = 0; v < s.vertices.size(); ++v)
      spheres.add(s.vertices[v], (1.0 + sphere_margin) * s.radius[v]);
    for (const Vec3& p : s.vertices) box.add(p);
  }
  /// The site p_v − r_v·d̂ in `x`; true when it is admissible.
  bool place(std::size_t v, const Vec3& d, Vec3& x) const {
    return vertex_site_of(surface, v, d, spheres, side, box, x);
  }
  const RefinedSurface& surface;
  RadiusGrid spheres;
  BoundingBox box;
  const Mesh mesh;  // before `side`, which keeps a reference to it
  const CGAL::Side_of_triangle_mesh<Mesh, K> side;
};

}  // namespace

std::vector<VertexSite> vertex_sites(const RefinedSurface& surface,
                                     const std::vector<std::uint32_t>& vertices,
                                     double sphere_margin) {
  std::vector<VertexSite> out;
  if (vertices.empty() || surface.radius.size() != surface.vertices.size()) return out;
  const VertexSiteTest test(surface, sphere_margin);
  const std::vector<Vec3> normal = vertex_normals(surface);
  std::vector<std::uint8_t> wanted(surface.vertices.size(), 0);
  for (std::uint32_t v : vertices)
    if (v < surface.vertices.size()) wanted[v] = 1;
  // Candidates: p_v − r_v·n_v, then the points of v's sphere below each of
  // its distinct triangle normals — any point of v's sphere in the fluid and
  // outside the other spheres joins the cap, and at a crease one site below
  // the mean normal does not fan both sides of the cap.
  std::vector<std::vector<Vec3>> triangle_normals(surface.vertices.size());
  for (const auto& t : surface.triangles) {
    const Vec3 n = cross(surface.vertices[t[1]] - surface.vertices[t[0]],
                         surface.vertices[t[2]] - surface.vertices[t[0]]);
    for (int i = 0; i < 3; ++i)
      if (wanted[t[i]]) triangle_normals[t[i]].push_back(n);
  }
  for (std::size_t v = 0; v < surface.vertices.size(); ++v) {
    if (!wanted[v]) continue;
    std::vector<Vec3> directions{normal[v]};
    for (const Vec3& n : triangle_normals[v]) {
      bool fresh = true;
      for (const Vec3& d : directions)
        if (dot(normalized(d), normalized(n)) > 0.999) fresh = false;
      if (fresh) directions.push_back(n);
    }
    for (const Vec3& d : directions) {
      Vec3 x;
      if (test.place(v, d, x)) out.push_back({x, static_cast<std::uint32_t>(v)});
    }
  }
  return out;
}

std::vector<VertexSite> directed_vertex_sites(const RefinedSurface& surface,
                                              const std::vector<VertexSiteRequest>& requests,
                                              double sphere_margin) {
  std::vector<VertexSite> out;
  if (requests.empty() || surface.radius.size() != surface.vertices.size()) return out;
  const VertexSiteTest test(surface, sphere_margin);
  for (const VertexSiteRequest& q : requests) {
    Vec3 x;
    // place() puts the site at p_v − r_v·d̂: an inward direction is −d.
    if (q.vertex < surface.vertices.size() && test.place(q.vertex, -q.inward, x))
      out.push_back({x, q.vertex});
  }
  return out;
}

}  // namespace urbanvoro
