// Delaunay dual → PolyMesh (thesis §2.2.1, §5.1.3). CGAL stays in this file.
#include "core/voronoi/build_voronoi.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <utility>

#include "core/util/huge_pages.h"
#include "core/util/topology.h"
#include "core/voronoi/short_edges.h"

namespace urbanvoro {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
constexpr std::uint32_t kNone = 0xffffffffu;

using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
using Cbb = CGAL::Delaunay_triangulation_cell_base_3<K>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<std::uint32_t, K, Cbb>;

/// CGAL's cell or vertex type, unchanged but for its name: the sequential
/// triangulation's Compact_containers of these types take their blocks from
/// the huge-page arena (the specialization of CGAL::Default::Get below;
/// core/util/huge_pages.h says why). A wrapper, because the TDS only names
/// the allocator through that default.
template <class Base>
struct OnHugePages : Base {
  using Base::Base;
  template <class Tds2>
  struct Rebind_TDS {
    using Other = OnHugePages<typename Base::template Rebind_TDS<Tds2>::Other>;
  };
};

}  // namespace
}  // namespace urbanvoro

namespace CGAL {
// Compact_container<T> picks its allocator as Default::Get<Default,
// CGAL_ALLOCATOR(T)>; for the wrapped types (and only those, all of this
// file) that is the arena.
template <class Base>
struct Default::Get<Default, std::allocator<urbanvoro::OnHugePages<Base>>> {
  using type = urbanvoro::HugePageArenaAllocator<urbanvoro::OnHugePages<Base>>;
};
}  // namespace CGAL

namespace urbanvoro {
namespace {

using SeqTds =
    CGAL::Triangulation_data_structure_3<OnHugePages<Vb>, OnHugePages<Cb>, CGAL::Sequential_tag>;
static_assert(
    std::is_same_v<SeqTds::Cell_range::allocator_type, HugePageArenaAllocator<SeqTds::Cell>>);
static_assert(
    std::is_same_v<SeqTds::Vertex_range::allocator_type, HugePageArenaAllocator<SeqTds::Vertex>>);
using SeqDT = CGAL::Delaunay_triangulation_3<K, SeqTds>;

using ParTds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Parallel_tag>;
using ParDT =
    CGAL::Delaunay_triangulation_3<K, ParTds, CGAL::Default,
                                   CGAL::Spatial_lock_grid_3<CGAL::Tag_priority_blocking>>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Vec3 to_vec(const Point& p) {
  return {p.x(), p.y(), p.z()};
}

std::string describe_site(std::size_t i, const Vec3& p) {
  std::ostringstream s;
  s.precision(17);
  s << "site " << i << " at (" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

/// Wall seconds per phase of the dual (VoronoiStats::phase_seconds), for
/// the benchmark's breakdown.
class PhaseClock {
 public:
  explicit PhaseClock(VoronoiStats& st) : st_(st) {}
  /// Ends the running phase and starts `name`.
  void next(const char* name) {
    const auto now = std::chrono::steady_clock::now();
    const double cpu = process_cpu_seconds();
    if (name_) {
      st_.phase_seconds.emplace_back(name_, std::chrono::duration<double>(now - t_).count());
      st_.phase_cpu_seconds.emplace_back(name_, cpu - cpu_);
    }
    name_ = name;
    t_ = now;
    cpu_ = cpu;
  }
  void stop() { next(nullptr); }

 private:
  VoronoiStats& st_;
  const char* name_ = nullptr;
  std::chrono::steady_clock::time_point t_;
  double cpu_ = 0;
  static double process_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  }
};

struct RawFace {
  std::int32_t owner = -1, neighbour = -1;  // neighbour -1: boundary face
  std::uint32_t outside_site = 0;           // tie-break for boundary faces
  std::uint32_t first = 0, size = 0;        // into its block's class-id buffer
  std::uint16_t patch = 0;                  // output patch (boundary faces)
  std::uint16_t block = 0;                  // the block of vertices that made it
};

/// Output patches: input patches mapped through the overrides; equal output
/// names merge in order of first appearance.
struct PatchMap {
  std::vector<std::uint32_t> input_to_output;
  std::vector<PolyMeshPatch> patches;
};

PatchMap map_patches(const std::vector<std::string>& names, const VoronoiOptions& options) {
  PatchMap m;
  std::map<std::string, std::uint32_t> by_name;
  for (const std::string& in : names) {
    PatchOverride o;
    if (auto it = options.patch_overrides.find(in); it != options.patch_overrides.end())
      o = it->second;
    const std::string name = o.name.empty() ? in : o.name;
    auto [it, fresh] = by_name.emplace(name, static_cast<std::uint32_t>(m.patches.size()));
    if (fresh) {
      PolyMeshPatch p;
      p.name = name;
      p.type = o.type.empty() ? default_patch_type(in) : o.type;
      m.patches.push_back(p);
    }
    m.input_to_output.push_back(it->second);
  }
  return m;
}

/// The walk's per-block results (about 0.8 MB each per block at a million
/// cells), each kind on an arena of its own. On small pages their page
/// faults (~10 µs each on this project's virtual machine) and TLB misses
/// were a large part of the walk (README, "Voronoi stage": with every
/// allocation on huge pages the walk took a third less CPU time). A block
/// fills per-thread buffers and copies them here at their exact size: on
/// huge pages, reserved but unused capacity is resident (consecutive pieces
/// share pages) and a buffer that grew would leave its old copy behind.
/// Separate arenas, so the faces' chunks go back when the faces are sorted,
/// as their memory did before (peak memory).
struct BlockFacesArena;
struct BlockLoopsArena;
using BlockFaces = ArenaVector<RawFace, BlockFacesArena>;
using BlockLoops = ArenaVector<std::uint32_t, BlockLoopsArena>;

/// What the dual walk produces while the triangulation is alive. Faces are
/// made per block of vertices (blocks run in parallel); each block keeps its
/// own loop buffer so no block waits for another.
struct DualParts {
  PolyMesh mesh;                  // cells, cell sites and patches filled in
  std::vector<BlockFaces> faces;  // per block, in walk order
  std::vector<BlockLoops> loops;  // per block: class roots of its faces
  HugePageVector<Vec3> centre;    // per tet; class roots carry the class point
};

/// Lexicographic order of sorted tet vertex (site) indices: a tet's name that
/// does not depend on where CGAL stored it.
using TetKey = std::array<std::uint32_t, 4>;

/// Parity of the permutation (p0 p1 p2 p3) of (0 1 2 3): CGAL stores every
/// finite cell positively oriented, so orientation(v_p0, v_p1, v_p2, v_p3) is
/// positive exactly for even permutations (no predicate needed).
bool odd_permutation(int p0, int p1, int p2, int p3) {
  const int p[4] = {p0, p1, p2, p3};
  int inversions = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) inversions += p[i] > p[j];
  return inversions & 1;
}

// Determinism (issue 4: the same mesh whatever the thread count). CGAL's
// Delaunay_triangulation_3 is unique for a point set (cospherical ties are
// broken by a symbolic perturbation in the points' lexicographic order, not
// by insertion order), but the parallel insertion stores its tetrahedra in a
// run-dependent order. Nothing below depends on that order: every
// per-tet figure is computed from the tet's vertices sorted by site index,
// the representative of a merged class is its member with the smallest
// TetKey, union-find partitions do not depend on the order of unions, each
// face loop starts at a point chosen by the points' values, and faces are
// sorted by unique keys before numbering.

/// One finite tetrahedron of the triangulation in flat form (32 bytes, two
/// per cache line): the dual's passes read these contiguous records instead
/// of chasing CGAL's cell and vertex handles, and the CGAL structure (the
/// stage's largest) can be freed before the dual is built.
struct FlatTet {
  std::array<std::uint32_t, 4> v;  // site indices, in CGAL's (positively oriented) slot order
  std::array<std::uint32_t, 4> n;  // the tet opposite slot i; kNone: an infinite cell
  /// Slot of `site`, which must be a vertex of this tet.
  /// Branch-free: which slot matches is data-dependent, so a comparison
  /// chain would branch unpredictably in the walk's inner loops.
  int slot(std::uint32_t site) const {
    return (v[1] == site) | (v[2] == site) << 1 | ((v[3] == site) * 3);
  }
  /// Slot opposite neighbour `tet`, which must be adjacent.
  int mirror(std::uint32_t tet) const {
    return (n[1] == tet) | (n[2] == tet) << 1 | ((n[3] == tet) * 3);
  }
};

struct FlatTriangulation {
  HugePageVector<FlatTet> tets;
  std::vector<std::uint32_t> order;     // site indices in CGAL's vertex storage order
  std::vector<std::uint32_t> site_tet;  // per site: an incident finite tet, kNone if none
};

/// Checks that the triangulation is a valid start for the dual (every site
/// its own vertex, 3D, no inside site on the convex hull) and copies it
/// into flat arrays. Cell infos are renumbered to the flat tet indices.
template <class DT>
FlatTriangulation flatten(DT& dt, const DualSites& sites) {
  using Vertex_handle = typename DT::Vertex_handle;
  const std::size_t n = sites.points.size();
  FlatTriangulation ft;
  // Every site must be a vertex of its own: a duplicate would silently steal
  // another site's cell.
  ft.order.reserve(n);
  {
    std::vector<std::uint8_t> seen(n, 0);
    std::size_t wrong = 0;
    for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
      if (v->info() >= n || seen[v->info()]) {
        ++wrong;
        continue;
      }
      seen[v->info()] = 1;
      if (to_vec(v->point()) != sites.points[v->info()]) ++wrong;
      ft.order.push_back(v->info());
    }
    if (wrong)
      throw VoronoiError("build_voronoi: " + std::to_string(wrong) +
                         " vertices carry the wrong site index");
    if (dt.number_of_vertices() != n) {
      for (std::size_t i = 0; i < n; ++i)
        if (!seen[i])
          throw VoronoiError("build_voronoi: " + describe_site(i, sites.points[i]) +
                             " coincides with another site; every Voronoi site needs its own "
                             "position (check the seed and interior sampling)");
    }
  }
  if (dt.dimension() < 3) throw VoronoiError("build_voronoi: the sites are coplanar; no 3D cells");

  // An inside site on the convex hull has an unbounded cell: the outside
  // seeds do not enclose the domain. Never write such a mesh.
  {
    std::vector<Vertex_handle> hull;
    dt.finite_adjacent_vertices(dt.infinite_vertex(), std::back_inserter(hull));
    Vertex_handle worst;
    for (Vertex_handle v : hull)
      if (sites.inside[v->info()] && (worst == Vertex_handle() || v->info() < worst->info()))
        worst = v;
    if (worst != Vertex_handle())
      throw VoronoiError("build_voronoi: inside " +
                         describe_site(worst->info(), to_vec(worst->point())) +
                         " lies on the convex hull of all sites, so its Voronoi cell is "
                         "unbounded; the outside sites must enclose every inside site");
  }

  // Tets numbered by their first vertex in storage order (a counting sort
  // on the smallest vertex rank): the walk visits the vertices in that
  // order, so the tets around each vertex are contiguous or were just
  // visited, and the per-tet arrays (circumcentres, class roots) are read
  // in the same cache-friendly order. Nothing downstream depends on the
  // numbering (see "Determinism" above).
  std::uint32_t count = 0;
  {
    std::vector<std::uint32_t> rank(n);
    for (std::uint32_t i = 0; i < ft.order.size(); ++i) rank[ft.order[i]] = i;
    std::vector<std::uint32_t> start(n + 1, 0);
    for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) {
      if (dt.is_infinite(c)) {
        c->info() = kNone;
        continue;
      }
      std::uint32_t r = rank[c->vertex(0)->info()];
      for (int i = 1; i < 4; ++i) r = std::min(r, rank[c->vertex(i)->info()]);
      c->info() = r;
      ++start[r + 1];
      ++count;
    }
    for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
    for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c)
      if (c->info() != kNone) c->info() = start[c->info()]++;
  }
  ft.tets.resize(count);
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    FlatTet& t = ft.tets[c->info()];
    for (int i = 0; i < 4; ++i) {
      t.v[i] = c->vertex(i)->info();
      t.n[i] = c->neighbor(i)->info();
    }
  }
  ft.site_tet.assign(n, kNone);
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
    ft.site_tet[v->info()] = v->cell()->info();
  return ft;
}

/// Where a face's loop starts: at its lexicographically smallest point (two
/// equal points in one face: the rotation whose point sequence is
/// smallest), so the output does not depend on where the walk entered the
/// ring of tets.
std::uint32_t loop_start(const std::uint32_t* p, std::uint32_t size,
                         const HugePageVector<Vec3>& centre) {
  auto lex_cmp = [&](std::uint32_t a, std::uint32_t b) {
    const Vec3 &u = centre[a], &v = centre[b];
    if (u.x != v.x) return u.x < v.x ? -1 : 1;
    if (u.y != v.y) return u.y < v.y ? -1 : 1;
    if (u.z != v.z) return u.z < v.z ? -1 : 1;
    return 0;
  };
  std::uint32_t start = 0;
  bool tie = false;
  for (std::uint32_t i = 1; i < size; ++i) {
    const int c = lex_cmp(p[i], p[start]);
    if (c < 0) {
      start = i;
      tie = false;
    } else if (c == 0) {
      tie = true;
    }
  }
  if (tie) {
    for (std::uint32_t s = 0; s < size; ++s) {
      if (s == start || lex_cmp(p[s], p[start]) != 0) continue;
      int c = 0;
      for (std::uint32_t i = 1; i < size && c == 0; ++i)
        c = lex_cmp(p[(s + i) % size], p[(start + i) % size]);
      if (c < 0) start = s;
    }
  }
  return start;
}

/// A floating-point filter in front of rule (b)'s exact in-sphere test, set
/// up once per tet: the in-sphere determinant of (p0, p1, p2, p3, e),
/// translated to p0 and expanded along e's row, so each of the tet's (up to
/// four) tests costs eight products instead of a 4x4 determinant. It only
/// ever proves that e is NOT on the sphere; everything else goes to CGAL's
/// exact predicate. Soundness: the computed determinant is a tree of at most
/// 14 roundings deep over the exactly translated coordinates (translation
/// 1, lifting 3, 2x2 minors 2, 3x3 minors 3, the expansion 4), so its error
/// is below 14u times the same tree evaluated on absolute values with
/// additions only (the "permanent", u = 2^-53, Higham's gamma bound); the
/// test uses 64u of the computed permanent plus an absolute floor that
/// covers underflow, and gives up when the permanent is not finite.
class InSphereFilter {
 public:
  InSphereFilter(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) : o_(p0) {
    double r[3][4], q[3][4];
    const Vec3* p[3] = {&p1, &p2, &p3};
    for (int i = 0; i < 3; ++i) {
      r[i][0] = p[i]->x - o_.x;
      r[i][1] = p[i]->y - o_.y;
      r[i][2] = p[i]->z - o_.z;
      r[i][3] = r[i][0] * r[i][0] + r[i][1] * r[i][1] + r[i][2] * r[i][2];
      for (int j = 0; j < 4; ++j) q[i][j] = std::fabs(r[i][j]);
    }
    // Minor j: the 3x3 determinant of the three rows without column j.
    static constexpr int kCols[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
    for (int j = 0; j < 4; ++j) {
      const int a = kCols[j][0], b = kCols[j][1], c = kCols[j][2];
      minor_[j] = r[0][a] * (r[1][b] * r[2][c] - r[1][c] * r[2][b]) -
                  r[0][b] * (r[1][a] * r[2][c] - r[1][c] * r[2][a]) +
                  r[0][c] * (r[1][a] * r[2][b] - r[1][b] * r[2][a]);
      perm_[j] = q[0][a] * (q[1][b] * q[2][c] + q[1][c] * q[2][b]) +
                 q[0][b] * (q[1][a] * q[2][c] + q[1][c] * q[2][a]) +
                 q[0][c] * (q[1][a] * q[2][b] + q[1][b] * q[2][a]);
    }
  }
  /// True when e is certainly not on the tet's circumsphere.
  bool off_sphere(const Vec3& e) const {
    const double x = e.x - o_.x, y = e.y - o_.y, z = e.z - o_.z, l = x * x + y * y + z * z;
    const double det = x * minor_[0] - y * minor_[1] + z * minor_[2] - l * minor_[3];
    const double perm =
        std::fabs(x) * perm_[0] + std::fabs(y) * perm_[1] + std::fabs(z) * perm_[2] + l * perm_[3];
    constexpr double kBound = 64.0 * 0x1p-53;
    return perm <= std::numeric_limits<double>::max() && std::fabs(det) > kBound * perm + 1e-280;
  }

 private:
  Vec3 o_;
  double minor_[4], perm_[4];
};

/// The dual on the flat triangulation (which it frees when done).
DualParts dual_of(FlatTriangulation& ft, const DualSites& sites,
                  const std::vector<std::string>& patch_names, const RefinedSurface* surface,
                  const VoronoiOptions& options, VoronoiStats& st, PhaseClock& clock,
                  const ProgressCallback& progress) {
  const std::size_t n = sites.points.size();
  auto report = [&](double f) {
    if (progress) progress(f);
  };
  const HugePageVector<FlatTet>& tets = ft.tets;
  const std::size_t nc = tets.size();
  st.delaunay_cells = nc;
  // The sites are read per tet, in tet order, which is not site order: a
  // copy on huge pages costs less than the TLB misses of the caller's array.
  const HugePageVector<Vec3> site_points(sites.points.begin(), sites.points.end());
  auto point = [&](std::uint32_t site) {
    const Vec3& p = site_points[site];
    return Point(p.x, p.y, p.z);
  };
  // The tet's vertex slots in increasing site order.
  auto sorted_slots = [&](const FlatTet& t) {
    std::array<int, 4> s{0, 1, 2, 3};
    std::sort(s.begin(), s.end(), [&](int a, int b) { return t.v[a] < t.v[b]; });
    return s;
  };
  auto key_of = [&](std::uint32_t k) {
    TetKey t = tets[k].v;
    std::sort(t.begin(), t.end());
    return t;
  };

  HugePageVector<Vec3> centre(nc);
  // The surface vertex the circumcentre is, if any.
  HugePageVector<std::uint32_t> snap(nc, kNone);
  // Rule (b): bit i: neighbour i is cospherical.
  HugePageVector<std::uint8_t> cosph(nc, 0);
  using CircleKey = std::pair<std::array<std::uint32_t, 3>, std::uint32_t>;
  tbb::enumerable_thread_specific<std::vector<CircleKey>> circle_parts;
  const K gt;
  // Rule (b): adjacent tets are one Voronoi vertex when the neighbour's
  // opposite vertex is exactly on the circumsphere (exact predicate;
  // symmetric, so each pair is tested once, from its lower index).
  const auto side = gt.side_of_oriented_sphere_3_object();
  auto cospherical_bits = [&](std::size_t k) {
    const FlatTet& t = tets[k];
    std::uint8_t bits = 0;
    std::optional<InSphereFilter> filter;
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t nb = t.n[i];
      if (nb == kNone || nb < k) continue;
      if (snap[k] != kNone && snap[k] == snap[nb]) continue;
      const FlatTet& o = tets[nb];
      const std::uint32_t e = o.v[o.mirror(static_cast<std::uint32_t>(k))];
      if (!filter)
        filter.emplace(site_points[t.v[0]], site_points[t.v[1]], site_points[t.v[2]],
                       site_points[t.v[3]]);
      if (filter->off_sphere(site_points[e])) continue;
      if (side(point(t.v[0]), point(t.v[1]), point(t.v[2]), point(t.v[3]), point(e)) ==
          CGAL::ON_ORIENTED_BOUNDARY)
        bits |= std::uint8_t(1u << i);
    }
    return bits;
  };
  // Per tet, independent (parallel): circumcentre and rules (a)/(a'); then
  // the exact in-sphere tests of rule (b) against the higher-index
  // neighbours, except where rule (a) merges the pair anyway (both snap to
  // one surface vertex: the cospherical caps, whose exact tests are the
  // slow ones).
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nc, 2048), [&](const auto& range) {
    const auto circumcentre = gt.construct_circumcenter_3_object();
    std::vector<CircleKey>& circle_keys = circle_parts.local();
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const FlatTet& t = tets[k];
      const std::array<int, 4> s = sorted_slots(t);
      centre[k] = to_vec(
          circumcentre(point(t.v[s[0]]), point(t.v[s[1]]), point(t.v[s[2]]), point(t.v[s[3]])));
      if (!surface) {
        cosph[k] = cospherical_bits(k);  // no snaps: one pass
        continue;
      }
      // The surface vertices on whose spheres each site lies by construction:
      // a seed on its triangle's three, a vertex site on its own one.
      std::array<std::array<std::uint32_t, 3>, 4> on;
      std::array<int, 4> non{};
      std::array<std::uint32_t, 4> site_of{};
      int seeds = 0;
      for (int i = 0; i < 4; ++i) {
        const std::uint32_t site = t.v[s[i]];
        site_of[i] = site;
        if (sites.triangle[site] >= 0) {
          on[i] = surface->triangles[sites.triangle[site]];
          non[i] = 3;
        } else if (!sites.vertex.empty() && sites.vertex[site] >= 0) {
          on[i][0] = static_cast<std::uint32_t>(sites.vertex[site]);
          non[i] = 1;
        }
        seeds += non[i] > 0;
      }
      if (seeds < 3) continue;
      // Vertices common to the sites other than `skip` (all of which lie on
      // some sphere): every such site lies on those vertices' spheres.
      auto common_vertices = [&](int skip, std::uint32_t* out) {
        int m = 0;
        const int first = skip == 0 ? 1 : 0;
        for (int j = 0; j < non[first]; ++j) {
          const std::uint32_t v = on[first][j];
          bool in_all = true;
          for (int i = 0; i < 4 && in_all; ++i) {
            if (i == skip || i == first) continue;
            in_all = std::find(on[i].begin(), on[i].begin() + non[i], v) != on[i].begin() + non[i];
          }
          if (in_all) out[m++] = v;
        }
        return m;
      };
      std::uint32_t common[3];
      const int ncommon = seeds == 4 ? common_vertices(-1, common) : 0;
      if (ncommon > 0) {
        // The four sites lie on v's sphere, so p_v is their circumcentre. Two
        // (or three) common vertices: a flat sliver around edge uv whose
        // computed circumcentre is ill-conditioned; the nearer vertex is the
        // one the neighbouring well-shaped tets snap to.
        std::uint32_t best = common[0];
        double best_d = squared_distance(centre[k], surface->vertices[best]);
        for (int i = 1; i < ncommon; ++i) {
          const double d = squared_distance(centre[k], surface->vertices[common[i]]);
          if (d < best_d) best = common[i], best_d = d;
        }
        snap[k] = best;
        centre[k] = surface->vertices[best];
        continue;
      }
      // Rule (a'): three sites on the circle where the spheres of u and v meet
      // (seeds of the two triangles of edge uv) fix that circle, so the
      // circumsphere depends only on (uv, fourth site): all tets with the same
      // key share one circumcentre, though rounding makes them differ.
      for (int o = 0; o < 4; ++o) {
        if (seeds == 3 && non[o] > 0) continue;
        std::uint32_t uv[3];
        if (common_vertices(o, uv) != 2) continue;
        circle_keys.push_back({{std::min(uv[0], uv[1]), std::max(uv[0], uv[1]), site_of[o]},
                               static_cast<std::uint32_t>(k)});
      }
    }
  });
  // With a surface the tests need every tet's snap first: a second pass.
  if (surface)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nc, 2048), [&](const auto& range) {
      for (std::size_t k = range.begin(); k != range.end(); ++k) cosph[k] = cospherical_bits(k);
    });
  report(0.55);
  clock.next("merge");

  // Merging (sequential, cheap): rule (b) pairs, rule (a) classes by their
  // surface vertex, rule (a') by circle key. The partition does not depend
  // on the order of the unions.
  UnionFind uf(0);
  reserve_huge_pages(uf.parent, nc);
  uf.parent.resize(nc);
  std::iota(uf.parent.begin(), uf.parent.end(), std::uint32_t{0});
  for (std::size_t k = 0; k < nc; ++k) {
    if (!cosph[k]) continue;
    for (int i = 0; i < 4; ++i)
      if (cosph[k] >> i & 1)
        if (uf.unite(static_cast<std::uint32_t>(k), tets[k].n[i])) ++st.cospherical_merges;
  }
  HugePageVector<std::uint8_t>().swap(cosph);
  if (surface) {
    std::vector<std::uint32_t> first_with_vertex(surface->vertices.size(), kNone);
    for (std::size_t k = 0; k < nc; ++k) {
      if (snap[k] == kNone) continue;
      ++st.snapped_to_surface_vertex;
      std::uint32_t& first = first_with_vertex[snap[k]];
      if (first == kNone)
        first = static_cast<std::uint32_t>(k);
      else
        uf.unite(first, static_cast<std::uint32_t>(k));
    }
  }
  {
    std::vector<CircleKey> circle_keys;
    for (auto& part : circle_parts) {
      circle_keys.insert(circle_keys.end(), part.begin(), part.end());
      std::vector<CircleKey>().swap(part);
    }
    std::sort(circle_keys.begin(), circle_keys.end());
    for (std::size_t i = 1; i < circle_keys.size(); ++i)
      if (circle_keys[i].first == circle_keys[i - 1].first &&
          uf.unite(circle_keys[i - 1].second, circle_keys[i].second))
        ++st.circle_merges;
  }
  // Roots in place: a union makes the smaller index the root, so parent[k]
  // <= k and one ascending pass resolves every tet to its root.
  std::vector<std::uint32_t>& root = uf.parent;
  for (std::size_t k = 0; k < nc; ++k) root[k] = root[root[k]];
  // The class point: its surface vertex if it has one (the smallest, should
  // two members disagree), else the circumcentre of its member with the
  // smallest TetKey (all members share it up to rounding).
  {
    HugePageVector<std::uint32_t> rep(nc, kNone), class_snap(nc, kNone);
    for (std::size_t k = 0; k < nc; ++k) {
      const std::uint32_t r = root[k];
      if (snap[k] != kNone) class_snap[r] = std::min(class_snap[r], snap[k]);
      if (r == k) continue;  // a root; its members come after it
      if (rep[r] == kNone) rep[r] = r;
      if (key_of(static_cast<std::uint32_t>(k)) < key_of(rep[r]))
        rep[r] = static_cast<std::uint32_t>(k);
    }
    for (std::size_t k = 0; k < nc; ++k) {
      if (snap[k] != kNone && snap[k] != class_snap[root[k]]) ++st.snap_conflicts;
      if (root[k] != k) continue;
      if (class_snap[k] != kNone)
        centre[k] = surface->vertices[class_snap[k]];
      else if (rep[k] != kNone)
        centre[k] = centre[rep[k]];
    }
  }
  report(0.65);
  // Only the class roots are needed from here on.
  HugePageVector<std::uint32_t>().swap(snap);

  // Cells: inside sites in site order.
  // Read per Delaunay edge at its far end (random order): on huge pages.
  std::vector<std::int32_t> cell_of = huge_page_vector<std::int32_t>(n, -1);
  PolyMesh mesh;
  reserve_huge_pages(mesh.cell_site, static_cast<std::size_t>(
                                         std::count(sites.inside.begin(), sites.inside.end(), 1)));
  for (std::size_t i = 0; i < n; ++i)
    if (sites.inside[i]) {
      cell_of[i] = static_cast<std::int32_t>(mesh.cell_count++);
      mesh.cell_site.push_back(sites.points[i]);
    }
  st.inside_sites = mesh.cell_count;

  const PatchMap pm = map_patches(patch_names, options);
  if (pm.patches.size() > 0xffff) throw VoronoiError("build_voronoi: more than 65535 patches");
  clock.next("walk");

  // Each Delaunay edge with an inside end, once: from its inside end, or
  // from the lower site of an internal edge. Walking the inside vertices
  // skips the outside–outside edges entirely. Vertices in storage order
  // (CGAL's spatial sort: neighbouring vertices' tets are close in the flat
  // array too), in fixed blocks that run in parallel and each fill their own
  // buffers; the blocks' faces are sorted by unique keys afterwards.
  struct Scratch {
    HugePageVector<std::uint32_t> cell_mark, site_mark;  // stamp: vertex's site + 1
    std::vector<std::uint32_t> incident, stack;
    std::vector<std::uint32_t> around;
    // The block's faces and loops as they are made; copied to the block's
    // arena buffers at their exact size when it is done (see BlockFaces).
    std::vector<RawFace> faces;
    std::vector<std::uint32_t> loop;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  struct Block {
    BlockFaces faces;
    BlockLoops loop;
    std::size_t vanished = 0, vanished_foreign = 0, foreign = 0, pinched = 0;
    std::string error;
  };
  const std::vector<std::uint32_t>& order = ft.order;
  const std::size_t nv = order.size();
  const std::size_t nblocks = std::min<std::size_t>(256, std::max<std::size_t>(1, nv / 2048));
  if (nblocks > 0xffff) throw VoronoiError("build_voronoi: too many blocks");
  std::vector<Block> blocks(nblocks);
  auto walk_block = [&](std::size_t bi) {
    Block& out = blocks[bi];
    Scratch& sc = scratch.local();
    if (sc.cell_mark.size() != nc) sc.cell_mark.assign(nc, 0);
    if (sc.site_mark.size() != n) sc.site_mark.assign(n, 0);
    const std::size_t v0 = nv * bi / nblocks, v1 = nv * (bi + 1) / nblocks;
    sc.faces.clear();
    sc.loop.clear();
    for (std::size_t vi = v0; vi < v1; ++vi) {
      const std::uint32_t a = order[vi];
      if (!sites.inside[a]) continue;
      const std::uint32_t stamp = a + 1;
      // The tets around a: a walk across the faces that contain a.
      sc.incident.clear();
      sc.stack.clear();
      {
        const std::uint32_t c0 = ft.site_tet[a];
        if (c0 == kNone) {
          out.error = "build_voronoi: inside cell touches infinity";
          return;
        }
        sc.cell_mark[c0] = stamp;
        sc.stack.push_back(c0);
      }
      while (!sc.stack.empty()) {
        const std::uint32_t c = sc.stack.back();
        sc.stack.pop_back();
        sc.incident.push_back(c);
        const FlatTet& t = tets[c];
        for (int i = 0; i < 4; ++i) {
          if (t.v[i] == a) continue;
          const std::uint32_t nb = t.n[i];
          // Unreachable after the hull check; kept as an invariant.
          if (nb == kNone) {
            out.error = "build_voronoi: inside cell touches infinity";
            return;
          }
          if (sc.cell_mark[nb] == stamp) continue;
          sc.cell_mark[nb] = stamp;
          sc.stack.push_back(nb);
        }
      }
      for (const std::uint32_t c : sc.incident) {
        const FlatTet& t = tets[c];
        const int ia = t.slot(a);
        for (int ib = 0; ib < 4; ++ib) {
          if (ib == ia) continue;
          const std::uint32_t b = t.v[ib];
          if (sc.site_mark[b] == stamp) continue;
          sc.site_mark[b] = stamp;
          if (sites.inside[b] && b < a) continue;  // done from b
          // The ring of tets around edge ab, from c: cross the facet (a, b,
          // w), whose opposite vertex in the current tet is x.
          int iw = -1, ix = -1;
          for (int i = 0; i < 4; ++i)
            if (i != ia && i != ib) (iw < 0 ? iw : ix) = i;
          // The polygon turns the way its cells turn around the edge (its
          // edges are dual to the facets, §2.2.1): the turn x → w is positive
          // about a → b exactly when the tet (a, b, x, w) is positively
          // oriented, i.e. (ia, ib, ix, iw) is an even permutation.
          const bool reverse = odd_permutation(ia, ib, ix, iw);
          sc.around.clear();
          std::uint32_t cur = static_cast<std::uint32_t>(c), w = t.v[iw], x = t.v[ix];
          do {
            sc.around.push_back(root[cur]);
            const FlatTet& ct = tets[cur];
            const std::uint32_t next = ct.n[ct.slot(x)];
            if (next == kNone) {
              out.error = "build_voronoi: inside cell touches infinity";
              return;
            }
            const FlatTet& nt = tets[next];
            const std::uint32_t e = nt.v[nt.mirror(cur)];
            x = w;
            w = e;
            cur = next;
          } while (cur != c);
          std::vector<std::uint32_t>& around = sc.around;
          if (reverse) std::reverse(around.begin(), around.end());
          // Merged circumcentres: drop consecutive repeats (cyclically).
          std::size_t m = 0;
          for (std::size_t i = 0; i < around.size(); ++i)
            if (m == 0 || around[i] != around[m - 1]) around[m++] = around[i];
          while (m > 1 && around[m - 1] == around[0]) --m;
          around.resize(m);
          const bool boundary = !sites.inside[b];
          const bool foreign =
              boundary && sites.triangle[b] >= 0 && sites.triangle[a] != sites.triangle[b];
          if (m < 3) {
            ++out.vanished;
            if (foreign) ++out.vanished_foreign;
            continue;
          }
          // A point that repeats non-consecutively (faces have ~5 points:
          // the quadratic test beats sorting a copy).
          bool pinched = false;
          for (std::size_t i = 0; i + 1 < m && !pinched; ++i)
            for (std::size_t j = i + 1; j < m; ++j)
              if (around[i] == around[j]) {
                pinched = true;
                break;
              }
          if (pinched) ++out.pinched;
          if (foreign) ++out.foreign;
          RawFace f;
          f.owner = cell_of[a];
          f.neighbour = boundary ? -1 : cell_of[b];
          if (boundary) {
            const std::uint32_t in_patch = sites.patch[b];
            if (in_patch >= pm.input_to_output.size()) {
              out.error = "build_voronoi: outside " + describe_site(b, sites.points[b]) +
                          " names patch " + std::to_string(in_patch) + " of " +
                          std::to_string(pm.input_to_output.size());
              return;
            }
            f.patch = static_cast<std::uint16_t>(pm.input_to_output[in_patch]);
          }
          f.outside_site = b;
          f.block = static_cast<std::uint16_t>(bi);
          f.first = static_cast<std::uint32_t>(sc.loop.size());
          f.size = static_cast<std::uint32_t>(m);
          // The loop in its final rotation now, while its tets are in cache.
          const auto start = loop_start(around.data(), f.size, centre);
          sc.loop.insert(sc.loop.end(), around.begin() + start, around.end());
          sc.loop.insert(sc.loop.end(), around.begin(), around.begin() + start);
          sc.faces.push_back(f);
        }
      }
    }
    out.faces.assign(sc.faces.begin(), sc.faces.end());
    out.loop.assign(sc.loop.begin(), sc.loop.end());
  };
  // Waves of blocks, so progress (which may throw Cancelled) is reported
  // from this thread only.
  constexpr std::size_t kWaves = 8;
  for (std::size_t wave = 0; wave < kWaves; ++wave) {
    const std::size_t b0 = nblocks * wave / kWaves, b1 = nblocks * (wave + 1) / kWaves;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(b0, b1, 1), [&](const auto& r) {
      for (std::size_t bi = r.begin(); bi != r.end(); ++bi) walk_block(bi);
    });
    for (std::size_t bi = b0; bi < b1; ++bi)
      if (!blocks[bi].error.empty()) throw VoronoiError(blocks[bi].error);
    report(0.65 + 0.25 * double(wave + 1) / double(kWaves));
  }
  clock.next("gather");
  scratch.clear();
  std::vector<std::uint32_t>().swap(uf.parent);
  ft = FlatTriangulation();  // the dual needs the tets no more
  DualParts parts;
  parts.faces.reserve(nblocks);
  parts.loops.reserve(nblocks);
  for (Block& b : blocks) {
    st.vanished_faces += b.vanished;
    st.vanished_foreign_faces += b.vanished_foreign;
    st.foreign_boundary_faces += b.foreign;
    st.pinched_faces += b.pinched;
    parts.faces.push_back(std::move(b.faces));
    parts.loops.push_back(std::move(b.loop));
  }
  report(0.9);
  mesh.patches = pm.patches;
  parts.mesh = std::move(mesh);
  parts.centre = std::move(centre);
  return parts;
}

/// OpenFOAM ordering and numbering, after the tets are freed (the peak
/// memory is set before this point).
PolyMesh assemble(DualParts&& parts, const VoronoiOptions& options, VoronoiStats& st,
                  PhaseClock& clock) {
  PolyMesh mesh = std::move(parts.mesh);
  const HugePageVector<Vec3>& centre = parts.centre;
  const std::size_t nc = centre.size();
  clock.next("order");
  // OpenFOAM order: internal faces upper-triangular (by owner, then
  // neighbour), then boundary faces by patch, owner and outside site. The
  // keys are unique (one face per Delaunay edge), so the order is too.
  // Internal faces: a counting sort by owner (linear, parallel over the
  // blocks; which thread places a face first does not matter, each owner's
  // faces are sorted by neighbour after). Boundary faces: a comparison sort.
  const std::size_t ncells = mesh.cell_count, nblocks = parts.faces.size();
  std::vector<std::uint32_t> first(ncells + 1, 0);         // internal faces: owner c's start
  std::vector<std::size_t> boundary_base(nblocks + 1, 0);  // block bi's first boundary face
  for (std::size_t bi = 0; bi < nblocks; ++bi) {
    std::size_t count = 0;
    for (const RawFace& f : parts.faces[bi]) {
      if (f.neighbour >= 0)
        ++first[f.owner + 1];
      else
        ++count;
    }
    boundary_base[bi + 1] = boundary_base[bi] + count;
  }
  for (std::size_t c = 0; c < ncells; ++c) first[c + 1] += first[c];
  const std::size_t internal = first[ncells], nf = internal + boundary_base[nblocks];
  for (std::size_t bi = 0; bi <= nblocks; ++bi) boundary_base[bi] += internal;
  HugePageVector<RawFace> faces(nf);
  {
    std::unique_ptr<std::atomic<std::uint32_t>[]> next(new std::atomic<std::uint32_t>[ncells]);
    for (std::size_t c = 0; c < ncells; ++c) next[c].store(first[c], std::memory_order_relaxed);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nblocks, 1), [&](const auto& range) {
      for (std::size_t bi = range.begin(); bi != range.end(); ++bi) {
        std::size_t bnext = boundary_base[bi];
        for (const RawFace& f : parts.faces[bi]) {
          if (f.neighbour >= 0)
            faces[next[f.owner].fetch_add(1, std::memory_order_relaxed)] = f;
          else
            faces[bnext++] = f;
        }
        BlockFaces().swap(parts.faces[bi]);
      }
    });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ncells, 4096), [&](const auto& range) {
      for (std::size_t c = range.begin(); c != range.end(); ++c)
        std::sort(faces.begin() + first[c], faces.begin() + first[c + 1],
                  [](const RawFace& p, const RawFace& q) { return p.neighbour < q.neighbour; });
    });
    tbb::parallel_sort(faces.begin() + internal, faces.end(),
                       [](const RawFace& p, const RawFace& q) {
                         if (p.patch != q.patch) return p.patch < q.patch;
                         if (p.owner != q.owner) return p.owner < q.owner;
                         return p.outside_site < q.outside_site;
                       });
  }
  std::vector<BlockFaces>().swap(parts.faces);

  mesh.face_offsets = huge_page_vector<std::uint32_t>(nf + 1, 0);
  for (std::size_t f = 0; f < nf; ++f)
    mesh.face_offsets[f + 1] = mesh.face_offsets[f] + faces[f].size;
  mesh.owner = huge_page_vector<std::int32_t>(nf);
  mesh.neighbour = huge_page_vector<std::int32_t>(internal);
  std::vector<std::uint32_t>& loops = mesh.face_points;  // class ids first, point ids after
  loops = huge_page_vector<std::uint32_t>(mesh.face_offsets[nf]);
  clock.next("copy");
  // Each face's loop, already in its canonical rotation (loop_start), in
  // OpenFOAM order (parallel, independent per face).
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& range) {
    for (std::size_t fi = range.begin(); fi != range.end(); ++fi) {
      if (fi + 8 < range.end()) {  // the sources lie in walk order, not face order
        const RawFace& g = faces[fi + 8];
        __builtin_prefetch(parts.loops[g.block].data() + g.first);
      }
      const RawFace& f = faces[fi];
      const std::uint32_t* p = parts.loops[f.block].data() + f.first;
      std::copy(p, p + f.size, loops.data() + mesh.face_offsets[fi]);
      mesh.owner[fi] = f.owner;
      if (fi < internal) mesh.neighbour[fi] = f.neighbour;
    }
  });
  std::vector<BlockLoops>().swap(parts.loops);
  clock.next("number");
  // Points numbered by first use in that face order, as a sequential walk
  // would: the first position of each class (an atomic minimum, whatever
  // the order of the threads), then the first positions counted per block.
  const std::size_t np = loops.size();
  HugePageVector<std::uint32_t> point_of(nc, kNone);
  if (tbb::this_task_arena::max_concurrency() == 1) {
    // One thread: the sequential walk itself (one pass, no atomics).
    // At most one point per tet; the exact bound avoids regrowth (and a
    // peak twice the size) on random sites, where almost every tet is a
    // Voronoi vertex of its own.
    reserve_huge_pages(mesh.points, nc);
    // The loops visit the classes in cell order, not memory order: fetch
    // a few entries ahead (the scan is latency-bound, not compute-bound).
    constexpr std::size_t kAhead = 16;
    for (std::size_t i = 0; i < np; ++i) {
      if (i + kAhead < np) {
        __builtin_prefetch(&point_of[loops[i + kAhead]]);
        __builtin_prefetch(&centre[loops[i + kAhead]]);
      }
      std::uint32_t& r = loops[i];
      if (point_of[r] == kNone) {
        point_of[r] = static_cast<std::uint32_t>(mesh.points.size());
        mesh.points.push_back(centre[r]);
      }
      r = point_of[r];
    }
  } else {
    std::unique_ptr<std::atomic<std::uint32_t>[]> first(new std::atomic<std::uint32_t>[nc]);
    advise_huge_pages(first.get(), nc * sizeof(std::atomic<std::uint32_t>));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nc, 16384), [&](const auto& range) {
      for (std::size_t k = range.begin(); k != range.end(); ++k)
        first[k].store(kNone, std::memory_order_relaxed);
    });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, np, 16384), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        std::atomic<std::uint32_t>& a = first[loops[i]];
        std::uint32_t cur = a.load(std::memory_order_relaxed);
        const auto pos = static_cast<std::uint32_t>(i);
        while (pos < cur && !a.compare_exchange_weak(cur, pos, std::memory_order_relaxed)) {
        }
      }
    });
    const std::size_t nblocks = std::max<std::size_t>(1, std::min<std::size_t>(1024, np / 8192));
    std::vector<std::uint32_t> base(nblocks + 1, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nblocks, 1), [&](const auto& range) {
      for (std::size_t b = range.begin(); b != range.end(); ++b) {
        std::uint32_t count = 0;
        for (std::size_t i = np * b / nblocks; i < np * (b + 1) / nblocks; ++i)
          count += first[loops[i]].load(std::memory_order_relaxed) == i;
        base[b + 1] = count;
      }
    });
    for (std::size_t b = 0; b < nblocks; ++b) base[b + 1] += base[b];
    reserve_huge_pages(mesh.points, base[nblocks]);
    mesh.points.resize(base[nblocks]);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nblocks, 1), [&](const auto& range) {
      for (std::size_t b = range.begin(); b != range.end(); ++b) {
        std::uint32_t next = base[b];
        for (std::size_t i = np * b / nblocks; i < np * (b + 1) / nblocks; ++i) {
          const std::uint32_t r = loops[i];
          if (first[r].load(std::memory_order_relaxed) != i) continue;
          point_of[r] = next;
          mesh.points[next++] = centre[r];
        }
      }
    });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, np, 16384), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) loops[i] = point_of[loops[i]];
    });
  }
  {
    std::size_t next = mesh.neighbour.size();
    std::size_t fi = next;
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
      mesh.patches[p].start = next;
      while (fi < faces.size() && faces[fi].patch == p) ++fi;
      mesh.patches[p].size = fi - next;
      next = fi;
    }
  }
  HugePageVector<RawFace>().swap(faces);
  clock.next("short edges");
  st.short_edge_cleanup = collapse_short_dual_edges(mesh, options.short_edge_relative);
  st.voronoi_vertices = mesh.points.size();
  clock.next("checks");
  // Invariants of a valid mesh: finite points, no zero-length edge, no
  // zero-area face. Non-finite values mean a bug: never hand them on.
  BoundingBox box;
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    if (!is_finite(mesh.points[i]))
      throw VoronoiError("build_voronoi: Voronoi vertex " + std::to_string(i) + " is not finite");
    box.add(mesh.points[i]);
  }
  const double diag = box.diagonal();
  // Squared thresholds: an edge of length <= 1e-12 diag, an area <= 1e-24 diag².
  const double min_edge2 = (1e-12 * diag) * (1e-12 * diag);
  const double min_area2 = (1e-24 * diag * diag) * (1e-24 * diag * diag);
  using Counts = std::pair<std::size_t, std::size_t>;  // short edges, tiny faces
  const Counts bad = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, mesh.face_count(), 4096), Counts{0, 0},
      [&](const auto& r, Counts c) {
        for (std::size_t f = r.begin(); f != r.end(); ++f) {
          const std::uint32_t b0 = mesh.face_offsets[f], e0 = mesh.face_offsets[f + 1];
          Vec3 area{}, p0 = mesh.points[mesh.face_points[b0]];
          for (std::uint32_t i = b0; i < e0; ++i) {
            const Vec3& u = mesh.points[mesh.face_points[i]];
            const Vec3& v = mesh.points[mesh.face_points[i + 1 < e0 ? i + 1 : b0]];
            if (squared_distance(u, v) <= min_edge2) ++c.first;
            area += cross(u - p0, v - p0);
          }
          if (0.25 * dot(area, area) <= min_area2) ++c.second;
        }
        return c;
      },
      [](Counts a, Counts b) {
        return Counts{a.first + b.first, a.second + b.second};
      });
  st.short_edges = bad.first;
  st.tiny_faces = bad.second;
  return mesh;
}

}  // namespace

std::string default_patch_type(const std::string& name) {
  std::string l(name);
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
  auto starts = [&](const char* p) { return l.rfind(p, 0) == 0; };
  if (l == "terrain" || starts("building") || l == "water" || starts("vegetation")) return "wall";
  return "patch";
}

namespace {

void check_sites(const DualSites& sites, const RefinedSurface* surface) {
  const std::size_t n = sites.points.size();
  if (sites.inside.size() != n || sites.triangle.size() != n || sites.patch.size() != n ||
      (!sites.vertex.empty() && sites.vertex.size() != n))
    throw VoronoiError("build_voronoi: DualSites arrays differ in length");
  if (n >= kNone) throw VoronoiError("build_voronoi: too many sites for 32-bit indices");
  for (std::size_t i = 0; i < n; ++i)
    if (!is_finite(sites.points[i]))
      throw VoronoiError("build_voronoi: " + describe_site(i, sites.points[i]) + " is not finite");
  if (surface)
    for (std::size_t i = 0; i < n; ++i)
      if (sites.triangle[i] >= 0 &&
          static_cast<std::size_t>(sites.triangle[i]) >= surface->triangles.size())
        throw VoronoiError("build_voronoi: " + describe_site(i, sites.points[i]) +
                           " names a triangle beyond the surface");
  if (surface && !sites.vertex.empty())
    for (std::size_t i = 0; i < n; ++i)
      if (sites.vertex[i] >= 0 &&
          static_cast<std::size_t>(sites.vertex[i]) >= surface->vertices.size())
        throw VoronoiError("build_voronoi: " + describe_site(i, sites.points[i]) +
                           " names a vertex beyond the surface");
}

/// Makes the vertex set of `dt` the sites (matching by exact position),
/// removing and inserting the difference and renumbering every vertex to
/// its site index. False (nothing changed) when more than a quarter of the
/// sites would change: a fresh insertion is faster then.
template <class DT>
bool update_vertices(DT& dt, const DualSites& sites, VoronoiStats& st) {
  const std::size_t n = sites.points.size();
  auto less = [&](std::uint32_t i, std::uint32_t j) {
    const Vec3 &u = sites.points[i], &v = sites.points[j];
    return u.x != v.x ? u.x < v.x : u.y != v.y ? u.y < v.y : u.z < v.z;
  };
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), std::uint32_t{0});
  tbb::parallel_sort(order.begin(), order.end(), less);
  std::vector<std::uint8_t> matched(n, 0);
  std::vector<typename DT::Vertex_handle> gone;
  std::size_t kept = 0;
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    const Vec3 p = to_vec(v->point());
    auto it = std::lower_bound(order.begin(), order.end(), p, [&](std::uint32_t i, const Vec3& q) {
      const Vec3& u = sites.points[i];
      return u.x != q.x ? u.x < q.x : u.y != q.y ? u.y < q.y : u.z < q.z;
    });
    if (it != order.end() && sites.points[*it] == p && !matched[*it]) {
      matched[*it] = 1;
      v->info() = *it;
      ++kept;
    } else {
      gone.push_back(v);
    }
  }
  if (gone.size() + (n - kept) > n / 4) return false;
  for (auto v : gone) dt.remove(v);
  typename DT::Vertex_handle hint;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (matched[i]) continue;
    const Vec3& p = sites.points[i];
    hint = dt.insert(Point(p.x, p.y, p.z), hint);
    hint->info() = i;  // a duplicate position: dual_of reports the site it lost
  }
  st.reused_triangulation = true;
  st.removed_sites = gone.size();
  st.inserted_sites = n - kept;
  return true;
}

}  // namespace

struct VoronoiTriangulation::Impl {
  std::unique_ptr<SeqDT> seq;
  std::unique_ptr<ParDT> par;
  void clear() {
    seq.reset();
    par.reset();
  }
};

VoronoiTriangulation::VoronoiTriangulation() : impl_(std::make_unique<Impl>()) {}
VoronoiTriangulation::~VoronoiTriangulation() = default;
VoronoiTriangulation::VoronoiTriangulation(VoronoiTriangulation&&) noexcept = default;
VoronoiTriangulation& VoronoiTriangulation::operator=(VoronoiTriangulation&&) noexcept = default;
void VoronoiTriangulation::clear() {
  impl_->clear();
}
bool VoronoiTriangulation::empty() const {
  return !impl_->seq && !impl_->par;
}

namespace {

/// The Voronoi stage proper; `keep` null: the triangulation is freed before
/// the OpenFOAM numbering (lower peak memory).
PolyMesh build_dual(const DualSites& sites, const std::vector<std::string>& patch_names,
                    const RefinedSurface* surface, VoronoiTriangulation::Impl* keep,
                    const VoronoiOptions& options, VoronoiStats* stats_out,
                    const ProgressCallback& progress) {
  check_sites(sites, surface);
  const std::size_t n = sites.points.size();
  VoronoiStats st;
  st.sites = n;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = options.threads <= 0 ? hw : options.threads;
  // Every TBB loop of the stage (the dual's too) runs on at most `threads`.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(threads));
  VoronoiTriangulation::Impl local;
  VoronoiTriangulation::Impl& tri = keep ? *keep : local;
  const auto t0 = std::chrono::steady_clock::now();
  // A kept triangulation of the other kind stays in use: the result does not
  // depend on which one made it.
  bool ready = false;
  try {
    if (tri.seq) ready = update_vertices(*tri.seq, sites, st);
    if (tri.par) ready = update_vertices(*tri.par, sites, st);
  } catch (...) {
    tri.clear();
    throw;
  }
  if (!ready) {
    tri.clear();
    std::vector<std::pair<Point, std::uint32_t>> pts;
    reserve_huge_pages(pts, n);
    for (std::size_t i = 0; i < n; ++i)
      pts.emplace_back(Point(sites.points[i].x, sites.points[i].y, sites.points[i].z),
                       static_cast<std::uint32_t>(i));
    if (threads < std::max(2, options.parallel_insertion_threads) || n < 20000) {
      tri.seq = std::make_unique<SeqDT>(pts.begin(), pts.end());
    } else {
      BoundingBox box;
      for (const Vec3& p : sites.points) box.add(p);
      CGAL::Bbox_3 bb(box.min.x, box.min.y, box.min.z, box.max.x, box.max.y, box.max.z);
      typename ParDT::Lock_data_structure locks(bb, 50);
      tri.par = std::make_unique<ParDT>(pts.begin(), pts.end(), &locks);
      // Later insertions and removals (update_vertices) are sequential.
      tri.par->set_lock_data_structure(nullptr);
    }
  }
  st.delaunay_seconds = seconds_since(t0);
  PhaseClock clock(st);
  clock.next("flatten");
  if (progress) progress(0.5);
  FlatTriangulation flat;
  try {
    flat = tri.seq ? flatten(*tri.seq, sites) : flatten(*tri.par, sites);
  } catch (...) {
    tri.clear();  // cell infos may be half renumbered: never reuse
    throw;
  }
  // Without a keeper the triangulation goes now: the dual reads the flat
  // copy (32 bytes a tet against CGAL's ~80 plus its vertices), so the peak
  // is CGAL's structure plus that copy, no longer CGAL's structure plus
  // the circumcentres and the dual's face buffers.
  if (!keep) tri.clear();
  clock.next("circumcentres");
  DualParts parts;
  try {
    parts = dual_of(flat, sites, patch_names, surface, options, st, clock, progress);
  } catch (...) {
    tri.clear();
    throw;
  }
  PolyMesh mesh = assemble(std::move(parts), options, st, clock);
  st.dual_seconds = seconds_since(t0) - st.delaunay_seconds;
  clock.stop();
  if (progress) progress(1.0);
  if (stats_out) *stats_out = st;
  return mesh;
}

}  // namespace

PolyMesh build_voronoi_dual(const DualSites& sites, const std::vector<std::string>& patch_names,
                            const RefinedSurface* surface, const VoronoiOptions& options,
                            VoronoiStats* stats, const ProgressCallback& progress) {
  return build_dual(sites, patch_names, surface, nullptr, options, stats, progress);
}

PolyMesh build_voronoi_dual(const DualSites& sites, const std::vector<std::string>& patch_names,
                            const RefinedSurface* surface, VoronoiTriangulation& keep,
                            const VoronoiOptions& options, VoronoiStats* stats,
                            const ProgressCallback& progress) {
  return build_dual(sites, patch_names, surface, &keep.impl(), options, stats, progress);
}

DualSites dual_sites(const RefinedSurface& surface, const Sites& sites) {
  DualSites d;
  const std::size_t n = 2 * sites.seed_pairs.size() + sites.interior.size();
  d.points.reserve(n);
  d.inside.reserve(n);
  d.triangle.reserve(n);
  d.patch.reserve(n);
  for (const SeedPair& s : sites.seed_pairs) {
    if (s.triangle >= surface.triangles.size())
      throw VoronoiError("build_voronoi: a seed pair names triangle " + std::to_string(s.triangle) +
                         " of " + std::to_string(surface.triangles.size()));
    const std::uint32_t patch =
        s.triangle < surface.triangle_patch.size() ? surface.triangle_patch[s.triangle] : 0;
    d.points.push_back(s.inside);
    d.inside.push_back(1);
    d.triangle.push_back(static_cast<std::int32_t>(s.triangle));
    d.patch.push_back(patch);
    d.points.push_back(s.outside);
    d.inside.push_back(0);
    d.triangle.push_back(static_cast<std::int32_t>(s.triangle));
    d.patch.push_back(patch);
  }
  if (!sites.interior_vertex.empty() && sites.interior_vertex.size() != sites.interior.size())
    throw VoronoiError("build_voronoi: Sites::interior_vertex has " +
                       std::to_string(sites.interior_vertex.size()) + " entries for " +
                       std::to_string(sites.interior.size()) + " interior sites");
  if (!sites.interior_vertex.empty()) d.vertex.assign(2 * sites.seed_pairs.size(), -1);
  for (std::size_t i = 0; i < sites.interior.size(); ++i) {
    d.points.push_back(sites.interior[i]);
    d.inside.push_back(1);
    d.triangle.push_back(-1);
    d.patch.push_back(0);
    if (!sites.interior_vertex.empty()) d.vertex.push_back(sites.interior_vertex[i]);
  }
  return d;
}

namespace {
std::vector<std::string> patch_names_of(const RefinedSurface& surface) {
  std::vector<std::string> names = surface.patch_names;
  if (names.empty()) names.push_back("boundary");
  return names;
}
}  // namespace

PolyMesh build_voronoi(const RefinedSurface& surface, const Sites& sites,
                       const VoronoiOptions& options, VoronoiStats* stats,
                       const ProgressCallback& progress) {
  PolyMesh mesh = build_voronoi_dual(dual_sites(surface, sites), patch_names_of(surface), &surface,
                                     options, stats, progress);
  mesh.origin = surface.origin;
  return mesh;
}

PolyMesh build_voronoi(const RefinedSurface& surface, const Sites& sites,
                       VoronoiTriangulation& keep, const VoronoiOptions& options,
                       VoronoiStats* stats, const ProgressCallback& progress) {
  PolyMesh mesh = build_voronoi_dual(dual_sites(surface, sites), patch_names_of(surface), &surface,
                                     keep, options, stats, progress);
  mesh.origin = surface.origin;
  return mesh;
}

}  // namespace urbanvoro
