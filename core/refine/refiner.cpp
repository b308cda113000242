#include "core/refine/refiner.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "core/refine/smoothing.h"
#include "core/refine/spatial.h"
#include "core/seeds/surface_seeds.h"
#include "core/util/errors.h"
#include "core/util/topology.h"

namespace urbanvoro {

const char* to_string(LimitingCondition c) {
  switch (c) {
    case LimitingCondition::sizing:
      return "sizing";
    case LimitingCondition::C1:
      return "C1";
    case LimitingCondition::C2:
      return "C2";
    case LimitingCondition::C3:
      return "C3";
    case LimitingCondition::C4:
      return "C4";
    case LimitingCondition::shrunk:
      return "shrunk";
    case LimitingCondition::floor:
      return "floor";
  }
  return "?";
}

namespace refine {

namespace {
constexpr std::uint32_t kNone = UINT32_MAX;
constexpr double kPi = 3.14159265358979323846;
// (A): the triplet must meet with √(−π) ≥ this × the smallest radius, so the
// two seeds are well separated for the floating-point Delaunay of §5.1.3.
constexpr double kHalfGapRelative = 1e-3;
// (B): a seed s counts as covered by sphere q when |s − p_q|² ≤ r_q²(1 + μ).
constexpr double kCoverMargin = 1e-6;
// Shrinking leaves twice the margin (on r, so four times on r²) behind.
constexpr double kShrinkFactor = 1.0 - 2.0 * kCoverMargin;
// Relative perturbation of the radii that makes co-circular configurations generic.
constexpr double kTieBreak = 1e-4;
// Acute features (compute_radii, C3): a protected edge whose dihedral, or a
// corner whose protected edges meet at an angle, below kAcuteDeg. Measured:
// the building with 45° walls needs the rule, the one with 60° converges
// without it (unchanged with it); 55° keeps both clear of the threshold.
constexpr double kAcuteDeg = 55.0;
// C3 slope of the cones of lower-ranked spheres at an acute feature.
constexpr double kAcuteLipschitz = 0.9;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  return cross(b - a, c - a);
}
/// cos of the largest corner angle of triangle (a, b, c).
double min_corner_cos(const Vec3& a, const Vec3& b, const Vec3& c) {
  auto corner = [](const Vec3& p, const Vec3& q, const Vec3& r) {
    return dot(normalized(q - p), normalized(r - p));
  };
  return std::min({corner(a, b, c), corner(b, c, a), corner(c, a, b)});
}
double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * length(triangle_normal(a, b, c));
}
}  // namespace

/// The input PLC with its features (thesis §4.1.1). Refined vertices
/// 0..input_vertices-1 are the input vertices; they never move.
struct InputPLC {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> patch;  // per triangle
  std::vector<std::uint32_t>
      region;  // per triangle: smooth region (connected across unprotected edges)
  std::uint32_t region_count = 0;
  std::vector<std::uint32_t> region_patch;
  std::vector<std::array<std::uint32_t, 2>> edges;       // endpoints, a < b
  std::vector<std::array<std::uint32_t, 2>> edge_faces;  // the two triangles
  std::vector<std::uint8_t> edge_protected;
  std::unordered_map<std::uint64_t, std::uint32_t> edge_index;
  std::vector<std::array<std::uint32_t, 3>> tri_edges;  // per triangle: its three edges
  // Per region: a protected edge has this region on both sides (a crease
  // that fades out inside the region, fandisk). Co-smoothness there is
  // local, see RefinerState::local_c1.
  std::vector<std::uint8_t> region_wraps;
  std::vector<std::uint8_t> corner;  // protected vertex
  // Acute features (see RefinerState::compute_radii, C3): per input edge, a
  // protected edge whose faces meet at a dihedral below kAcuteDeg; per input
  // vertex, one on such an edge or a corner whose protected edges meet at
  // less than kAcuteDeg.
  std::vector<std::uint8_t> edge_acute, vertex_acute;
  bool any_acute = false;
  std::vector<std::vector<std::uint32_t>> vertex_regions;  // sorted
  // Unit normal per triangle and the triangles around each vertex (CSR): the
  // orientation of the surface that refined triangles are checked against
  // (RefinerState::surface_cos).
  std::vector<Vec3> face_normal;
  std::vector<std::uint32_t> vface_begin, vface;
  TriangleTree tree;
};

/// Own compact triangle-adjacency structure (not OpenMesh / Surface_mesh):
/// the refinement only splits edges and flips them, every quantity it needs
/// is a plain array indexed by triangle or half-edge (t*3 + e, edge e of t
/// runs from corner e to corner e+1), which TBB loops read without locks,
/// indices are stable and assigned in a fixed order (determinism), and the
/// snapshot is a memcpy of a few vectors.
struct Mesh {
  std::vector<Vec3> pos;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::uint32_t> adj;  // per half-edge: the opposite half-edge
  std::vector<std::uint8_t> prot;  // per half-edge: protected (both sides agree)
  std::vector<std::uint32_t> tri_patch, tri_region;
  std::vector<std::uint32_t> vtri;  // per vertex: one incident triangle
  // Where a vertex lives on the PLC (§4.2.4: stays there).
  enum Kind : std::uint8_t { input_vertex, edge_vertex, face_vertex };
  std::vector<Kind> kind;
  std::vector<std::uint32_t> host;    // input edge (edge_vertex) or region (face_vertex)
  std::vector<double> param;          // edge_vertex: position along the input edge
  std::vector<std::uint32_t> on_tri;  // face_vertex: the input triangle it lies on
  // Co-smooth classes: sorted region lists, stored in a pool.
  std::vector<std::uint32_t> region_begin, region_count, region_pool;

  std::uint32_t vertex(std::uint32_t h) const { return tris[h / 3][h % 3]; }
  std::uint32_t vertex_to(std::uint32_t h) const { return tris[h / 3][(h % 3 + 1) % 3]; }
  std::uint32_t opposite(std::uint32_t h) const { return tris[h / 3][(h % 3 + 2) % 3]; }
  void link(std::uint32_t a, std::uint32_t b) {
    adj[a] = b;
    adj[b] = a;
  }
  /// Half-edge u→v or v→u, kNone when the edge does not exist.
  std::uint32_t find_halfedge(std::uint32_t u, std::uint32_t v) const {
    const std::uint32_t t0 = vtri[u];
    std::uint32_t t = t0;
    for (int guard = 0; guard < 100000; ++guard) {
      const auto& tr = tris[t];
      const int i = tr[0] == u ? 0 : (tr[1] == u ? 1 : 2);
      if (tr[(i + 1) % 3] == v) return t * 3 + i;
      if (tr[(i + 2) % 3] == v) return t * 3 + (i + 2) % 3;
      t = adj[t * 3 + (i + 2) % 3] / 3;
      if (t == t0) break;
    }
    return kNone;
  }
  bool co_smooth(std::uint32_t u, std::uint32_t v) const {
    const std::uint32_t* a = &region_pool[region_begin[u]];
    const std::uint32_t* ae = a + region_count[u];
    const std::uint32_t* b = &region_pool[region_begin[v]];
    const std::uint32_t* be = b + region_count[v];
    while (a != ae && b != be) {
      if (*a == *b) return true;
      if (*a < *b)
        ++a;
      else
        ++b;
    }
    return false;
  }
  bool has_region(std::uint32_t v, std::uint32_t r) const {
    const std::uint32_t* a = &region_pool[region_begin[v]];
    return std::binary_search(a, a + region_count[v], r);
  }
  std::uint32_t add_vertex(const Vec3& p, Kind k, std::uint32_t h, double t,
                           const std::vector<std::uint32_t>& regions) {
    const auto id = static_cast<std::uint32_t>(pos.size());
    pos.push_back(p);
    kind.push_back(k);
    host.push_back(h);
    param.push_back(t);
    on_tri.push_back(kNone);
    vtri.push_back(kNone);
    region_begin.push_back(static_cast<std::uint32_t>(region_pool.size()));
    region_count.push_back(static_cast<std::uint32_t>(regions.size()));
    region_pool.insert(region_pool.end(), regions.begin(), regions.end());
    return id;
  }
  std::uint32_t add_triangle(std::uint32_t patch, std::uint32_t region) {
    const auto t = static_cast<std::uint32_t>(tris.size());
    tris.push_back({kNone, kNone, kNone});
    adj.insert(adj.end(), 3, kNone);
    prot.insert(prot.end(), 3, 0);
    tri_patch.push_back(patch);
    tri_region.push_back(region);
    return t;
  }

  /// Splits the edge of half-edge h at new vertex m (thesis §4.2.3, Fig. 4.2b):
  /// both incident triangles become two, patches and the protected status of
  /// the two halves are kept.
  void split_edge(std::uint32_t h, std::uint32_t m) {
    const std::uint32_t t = h / 3, e = h % 3, g = adj[h], t2 = g / 3, e2 = g % 3;
    const std::uint32_t a = tris[t][e], b = tris[t][(e + 1) % 3], c = tris[t][(e + 2) % 3];
    const std::uint32_t d = tris[t2][(e2 + 2) % 3];
    const std::uint32_t bc = t * 3 + (e + 1) % 3, ca = t * 3 + (e + 2) % 3;
    const std::uint32_t ad = t2 * 3 + (e2 + 1) % 3, db = t2 * 3 + (e2 + 2) % 3;
    const std::uint32_t Tbc = adj[bc], Tca = adj[ca], Tad = adj[ad], Tdb = adj[db];
    const std::uint8_t Pab = prot[h], Pbc = prot[bc], Pca = prot[ca], Pad = prot[ad],
                       Pdb = prot[db];
    const std::uint32_t t3 = add_triangle(tri_patch[t], tri_region[t]);
    const std::uint32_t t4 = add_triangle(tri_patch[t2], tri_region[t2]);
    tris[t] = {a, m, c};
    tris[t3] = {m, b, c};
    tris[t2] = {b, m, d};
    tris[t4] = {m, a, d};
    link(t * 3 + 0, t4 * 3 + 0);
    link(t3 * 3 + 0, t2 * 3 + 0);
    link(t * 3 + 1, t3 * 3 + 2);
    link(t2 * 3 + 1, t4 * 3 + 2);
    link(t * 3 + 2, Tca);
    link(t3 * 3 + 1, Tbc);
    link(t2 * 3 + 2, Tdb);
    link(t4 * 3 + 1, Tad);
    prot[t * 3 + 0] = prot[t4 * 3 + 0] = prot[t3 * 3 + 0] = prot[t2 * 3 + 0] = Pab;
    prot[t * 3 + 1] = prot[t3 * 3 + 2] = prot[t2 * 3 + 1] = prot[t4 * 3 + 2] = 0;
    prot[t * 3 + 2] = Pca;
    prot[t3 * 3 + 1] = Pbc;
    prot[t2 * 3 + 2] = Pdb;
    prot[t4 * 3 + 1] = Pad;
    vtri[a] = t;
    vtri[b] = t3;
    vtri[c] = t;
    vtri[d] = t2;
    vtri[m] = t;
  }

  /// Splits triangle t (a, b, c) at new vertex m into (a, b, m), (b, c, m),
  /// (c, a, m): the insertion of Delaunay refinement (§4.2.3, see
  /// RefinerState::split). The outer edges keep their protected status.
  void split_face(std::uint32_t t, std::uint32_t m) {
    const std::uint32_t a = tris[t][0], b = tris[t][1], c = tris[t][2];
    const std::uint32_t Tab = adj[t * 3 + 0], Tbc = adj[t * 3 + 1], Tca = adj[t * 3 + 2];
    const std::uint8_t Pab = prot[t * 3 + 0], Pbc = prot[t * 3 + 1], Pca = prot[t * 3 + 2];
    const std::uint32_t t1 = add_triangle(tri_patch[t], tri_region[t]);
    const std::uint32_t t2 = add_triangle(tri_patch[t], tri_region[t]);
    tris[t] = {a, b, m};
    tris[t1] = {b, c, m};
    tris[t2] = {c, a, m};
    link(t * 3 + 0, Tab);
    link(t1 * 3 + 0, Tbc);
    link(t2 * 3 + 0, Tca);
    link(t * 3 + 1, t1 * 3 + 2);
    link(t1 * 3 + 1, t2 * 3 + 2);
    link(t2 * 3 + 1, t * 3 + 2);
    prot[t * 3 + 0] = Pab;
    prot[t1 * 3 + 0] = Pbc;
    prot[t2 * 3 + 0] = Pca;
    for (std::uint32_t x : {t, t1, t2}) prot[x * 3 + 1] = prot[x * 3 + 2] = 0;
    vtri[a] = t;
    vtri[b] = t1;
    vtri[c] = t2;
    vtri[m] = t;
  }

  /// Flips the (unprotected) edge of half-edge h: (a,b,c),(b,a,d) → (c,a,d),(d,b,c).
  void flip(std::uint32_t h) {
    const std::uint32_t t = h / 3, e = h % 3, g = adj[h], t2 = g / 3, e2 = g % 3;
    const std::uint32_t a = tris[t][e], b = tris[t][(e + 1) % 3], c = tris[t][(e + 2) % 3];
    const std::uint32_t d = tris[t2][(e2 + 2) % 3];
    const std::uint32_t bc = t * 3 + (e + 1) % 3, ca = t * 3 + (e + 2) % 3;
    const std::uint32_t ad = t2 * 3 + (e2 + 1) % 3, db = t2 * 3 + (e2 + 2) % 3;
    const std::uint32_t Tbc = adj[bc], Tca = adj[ca], Tad = adj[ad], Tdb = adj[db];
    const std::uint8_t Pbc = prot[bc], Pca = prot[ca], Pad = prot[ad], Pdb = prot[db];
    tris[t] = {c, a, d};
    tris[t2] = {d, b, c};
    link(t * 3 + 0, Tca);
    link(t * 3 + 1, Tad);
    link(t2 * 3 + 0, Tdb);
    link(t2 * 3 + 1, Tbc);
    link(t * 3 + 2, t2 * 3 + 2);
    prot[t * 3 + 0] = Pca;
    prot[t * 3 + 1] = Pad;
    prot[t2 * 3 + 0] = Pdb;
    prot[t2 * 3 + 1] = Pbc;
    prot[t * 3 + 2] = prot[t2 * 3 + 2] = 0;
    vtri[a] = t;
    vtri[c] = t;
    vtri[b] = t2;
    vtri[d] = t2;
  }
};

class RefinerState {
 public:
  RefinerState(const Domain& domain, const CaseConfig& config);

  IterationReport step();
  /// step() that can be interrupted: see Refiner::step(cancel). Without
  /// `keep_state` (Refiner::run) no checkpoint is taken and a cancelled
  /// refiner is finished instead.
  IterationReport cancellable_step(const std::atomic<bool>* cancel, bool keep_state = true);
  /// Another thread may call get_snapshot() while step() runs (the GUI).
  std::shared_ptr<const RefinementSnapshot> get_snapshot() const {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    return snapshot_;
  }
  void set_snapshot(std::shared_ptr<const RefinementSnapshot> s) {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    snapshot_ = std::move(s);
  }
  Refiner::InputFeatures input_features() const {
    Refiner::InputFeatures f;
    for (auto e : in_.edge_protected) f.protected_edges += e != 0;
    for (auto c : in_.corner) f.corners += c != 0;
    f.smooth_regions = in_.region_count;
    return f;
  }
  std::vector<IterationReport> history;
  bool finished = false;
  std::string stop_reason;

 private:
  template <class F>
  void parallel(std::size_t n, F&& f) {
    // The long loops of a step all run here, so this is where a cancel is
    // seen: chunks after it are skipped and the step unwinds (cancellable_step).
    const std::atomic<bool>* cancel = cancel_;
    arena_.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          if (cancel && cancel->load(std::memory_order_relaxed)) return;
                          for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
                        });
    });
    if (cancel && cancel->load()) throw Cancelled();
  }
  const std::atomic<bool>* cancel_ = nullptr;  // set during cancellable_step only
  void analyse_input(const Domain& domain);
  void build_mesh();
  void compute_radii();
  /// Where a vertex of a wrapping region may reach without crossing a
  /// sharp feature (local co-smoothness, see local_c1).
  struct LocalPatch {
    double reach = 0;                    // radius of the ball the walk stayed in
    std::vector<std::uint32_t> reached;  // input triangles reached (sorted)
    std::vector<std::uint32_t> anchors;  // input triangles that contain the vertex (sorted)
  };
  double local_c1(std::uint32_t v, double r, LocalPatch& lp) const;
  bool locally_apart(std::uint32_t i, std::uint32_t j, double d2,
                     const std::vector<LocalPatch>& local) const;
  std::size_t flip_to_regular();
  /// Faithfulness of refined triangles to the input surface (see
  /// flip_to_regular): corner_cos is the largest cosine between n (unit) and
  /// the normal of an input triangle at vertex v — the triangle a face vertex
  /// lies on; for a vertex on an input edge or an input vertex, those around
  /// it in `region` (all of them when none is). surface_cos is the smallest
  /// corner_cos over a triangle's corners: below 0 the triangle is folded over
  /// against the surface at a corner. The initializer-list form takes a
  /// point about to be inserted on input triangle f as the corner {kNone, f}.
  double corner_cos(std::uint32_t v, const Vec3& n, std::uint32_t region) const;
  double surface_cos(const Vec3& a, const Vec3& b, const Vec3& c,
                     std::initializer_list<std::pair<std::uint32_t, std::uint32_t>> corners,
                     std::uint32_t region) const;
  double surface_cos(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t region) const;
  /// The flip of edge ab in (a,b,c),(b,a,d); the insertion of point p (on
  /// input triangle f) into triangle T; the bisection of the edge of
  /// half-edge h at p: each keeps the refined surface faithful to the input.
  bool flip_keeps_surface(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d,
                          std::uint32_t region, std::uint32_t patch) const;
  bool insertion_keeps_surface(std::uint32_t T, const Vec3& p, std::uint32_t f) const;
  /// cos(2θ) for the patch's sharp angle θ, at least 0 (see flip_keeps_surface).
  double split_cos_limit(std::uint32_t patch) const {
    const double c = patch_cos_sharp_[patch];
    return std::max(0.0, 2 * c * c - 1);
  }
  bool bisection_keeps_surface(std::uint32_t h, const Vec3& p, std::uint32_t f) const;
  /// Recomputes Mesh::on_tri of the face vertices (after smoothing moved them).
  void locate_face_vertices();
  struct CoverEvent {
    std::uint32_t triangle, side, sphere;
  };
  /// Seeds and covering spheres of the triangles in `subset` (all when
  /// null); `events` lists every covered seed of the whole surface after.
  void evaluate_seeds(const std::vector<std::uint32_t>* subset, std::vector<CoverEvent>& events);
  /// One shrinking round; returns the spheres shrunk in it (ascending).
  std::vector<std::uint32_t> shrink(const std::vector<CoverEvent>& events,
                                    std::vector<std::uint8_t>& shrunk, std::size_t& newly_shrunk);
  std::vector<std::array<std::uint32_t, 2>> cover_;  // per triangle and side: covering sphere
  bool seeds_of(std::uint32_t t, SeedPair& s) const {
    const auto& tr = mesh_.tris[t];
    return triangle_seed_pair(mesh_.pos[tr[0]], radius_[tr[0]], mesh_.pos[tr[1]], radius_[tr[1]],
                              mesh_.pos[tr[2]], radius_[tr[2]], s, kHalfGapRelative);
  }
  bool covers(std::uint32_t q, const Vec3& s) const {
    return squared_distance(mesh_.pos[q], s) <= radius_[q] * radius_[q] * (1.0 + kCoverMargin);
  }
  std::size_t split(const std::vector<std::uint32_t>& bad_triangles,
                    const std::vector<std::uint32_t>& open_edges, std::size_t& split_protected);
  Vec3 project_to_region(const Vec3& p, std::uint32_t region,
                         std::uint32_t* triangle = nullptr) const;
  /// §4.2.4: smoothing passes before the radii (core/refine/smoothing.h).
  void smooth_surface(IterationReport& rep);
  /// A run with smoothing that stops unconverged starts over without it
  /// (termination: at most twice the iteration limit), so smoothing never
  /// costs a case its convergence. Returns true when it restarted.
  bool retry_without_smoothing();
  bool smoothing_active() const {
    return config_.limits.smoothing_iterations > 0 && !smoothing_suspended_;
  }
  // While smoothing, a stall this long gives up on it (u.off, which does not
  // converge with smoothing: 78 iterations before giving up with the default
  // patience of 25, 37 with 8; then 36 without smoothing to converge).
  static constexpr int kSmoothingPatience = 8;
  std::unique_ptr<SurfaceSmoother> smoother_;
  Mesh initial_mesh_;  // the input mesh, kept when smoothing is on
  bool smoothing_suspended_ = false;
  int iteration_base_ = 0;  // iteration_ at the restart
  void publish(const IterationReport& rep, const std::vector<std::uint8_t>& bad);
  double max_area(std::uint32_t patch) const { return patch_max_area_[patch]; }

  CaseConfig config_;
  tbb::task_arena arena_;
  std::vector<std::string> patch_names_;
  Vec3 origin_;
  double diagonal_ = 1;
  InputPLC in_;
  Mesh mesh_;
  std::vector<double> patch_max_area_, patch_sizing_, patch_cos_sharp_;
  std::vector<double> radius_;
  std::vector<LimitingCondition> condition_;
  PointTree tree_;
  std::vector<Vec3> split_pos_;  // positions before this split pass
  PointTree split_tree_;         // over split_pos_ (mesh_.pos grows while splitting)
  std::vector<SeedPair> seeds_;
  std::vector<std::uint8_t> seed_valid_;
  int iteration_ = 0;
  std::size_t best_bad_ = SIZE_MAX;
  int since_best_ = 0;
  bool converged_ = false;
  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const RefinementSnapshot> snapshot_;
};

RefinerState::RefinerState(const Domain& domain, const CaseConfig& config)
    : config_(config),
      arena_(config.threads > 0 ? config.threads : tbb::task_arena::automatic),
      patch_names_(domain.surface.patch_names),
      origin_(domain.surface.origin) {
  if (!(config.lipschitz >= 0 && config.lipschitz < 1))
    throw CaseError("lipschitz", "must lie in [0, 1) (thesis §3.2.3 C3); got " +
                                     std::to_string(config.lipschitz));
  if (!(config.deep_coverage_alpha > 0 && config.deep_coverage_alpha < 1))
    throw CaseError("deep_coverage_alpha", "must lie in (0, 1) (thesis §3.2.3 C4); got " +
                                               std::to_string(config.deep_coverage_alpha));
  if (config.limits.max_iterations < 0)
    throw CaseError("limits.max_iterations", "must not be negative");
  if (!(config.limits.min_radius_relative > 0 && config.limits.min_radius_relative < 0.1))
    throw CaseError("limits.min_radius_relative", "must lie in (0, 0.1)");
  if (domain.surface.triangles.empty()) throw CaseError("", "the domain has no triangles");
  BoundingBox box = domain.bbox;
  if (box.empty())
    for (const Vec3& p : domain.surface.points) box.add(p);
  diagonal_ = box.diagonal();
  if (!(diagonal_ > 0) || !std::isfinite(diagonal_))
    throw CaseError("", "the domain has no extent");
  const double auto_area = Refiner::automatic_max_triangle_area(domain);
  const std::size_t np = std::max<std::size_t>(patch_names_.size(), 1);
  patch_max_area_.resize(np);
  patch_sizing_.resize(np);
  patch_cos_sharp_.resize(np);
  for (std::size_t p = 0; p < np; ++p) {
    const std::string name = p < patch_names_.size() ? patch_names_[p] : std::string();
    const PatchParams& pp = config.params_for(name);
    if (!(pp.max_triangle_area >= 0) || !std::isfinite(pp.max_triangle_area))
      throw CaseError("patches." + name + ".max_triangle_area", "must be >= 0 (0 = automatic)");
    if (!(pp.sharp_angle_deg > 0 && pp.sharp_angle_deg <= 180))
      throw CaseError("patches." + name + ".sharp_angle_deg", "must lie in (0, 180]");
    const double area = pp.max_triangle_area > 0 ? pp.max_triangle_area : auto_area;
    patch_max_area_[p] = area;
    // Sizing radius (§4.1.2): the edge of the equilateral triangle of that
    // area; its circumradius is 0.577× that, so equal spheres of this size
    // over well-shaped triangles of that area always meet (A).
    patch_sizing_[p] = std::sqrt(4.0 * area / std::sqrt(3.0));
    patch_cos_sharp_[p] = std::cos(pp.sharp_angle_deg * kPi / 180.0);
  }
  analyse_input(domain);
  build_mesh();
  if (config_.limits.smoothing_iterations > 0) initial_mesh_ = mesh_;
}

void RefinerState::analyse_input(const Domain& domain) {
  const TriangleSoup& s = domain.surface;
  in_.points = s.points;
  in_.triangles.assign(s.triangles.begin(), s.triangles.end());
  in_.patch = s.triangle_patch;
  in_.patch.resize(in_.triangles.size(), 0);
  const std::size_t nt = in_.triangles.size();
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i)
      if (in_.triangles[t][i] >= in_.points.size())
        throw CaseError("", "triangle index out of range");
  // Edges and their two faces (the Domain is a closed 2-manifold).
  std::vector<std::array<std::uint32_t, 2>> half(nt * 3);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = in_.triangles[t][i], b = in_.triangles[t][(i + 1) % 3];
      auto [it, fresh] =
          in_.edge_index.emplace(edge_key(a, b), static_cast<std::uint32_t>(in_.edges.size()));
      if (fresh) {
        in_.edges.push_back({std::min(a, b), std::max(a, b)});
        in_.edge_faces.push_back({static_cast<std::uint32_t>(t), kNone});
      } else {
        if (in_.edge_faces[it->second][1] != kNone)
          throw CaseError(
              "",
              "the surface is not 2-manifold (an edge has more than two faces); run validate()");
        in_.edge_faces[it->second][1] = static_cast<std::uint32_t>(t);
      }
    }
  }
  const std::size_t ne = in_.edges.size();
  in_.edge_protected.assign(ne, 0);
  std::vector<Vec3> fn(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tr = in_.triangles[t];
    fn[t] = normalized(triangle_normal(in_.points[tr[0]], in_.points[tr[1]], in_.points[tr[2]]));
  }
  in_.face_normal = fn;
  in_.vface_begin.assign(in_.points.size() + 1, 0);
  for (const auto& tr : in_.triangles)
    for (std::uint32_t v : tr) ++in_.vface_begin[v + 1];
  for (std::size_t v = 0; v < in_.points.size(); ++v) in_.vface_begin[v + 1] += in_.vface_begin[v];
  in_.vface.resize(nt * 3);
  {
    std::vector<std::uint32_t> fill(in_.vface_begin.begin(), in_.vface_begin.end() - 1);
    for (std::size_t t = 0; t < nt; ++t)
      for (std::uint32_t v : in_.triangles[t]) in_.vface[fill[v]++] = static_cast<std::uint32_t>(t);
  }
  for (std::size_t e = 0; e < ne; ++e) {
    const auto [f, g] = in_.edge_faces[e];
    if (g == kNone)
      throw CaseError("", "the surface is not closed (an edge has one face); run validate()");
    // §4.1.1: protected when the faces' patches differ, or when the dihedral
    // is sharper than the threshold of either patch (N(f_r)·N(f_l) < cos θ).
    const bool patch_boundary = in_.patch[f] != in_.patch[g];
    const double cos_theta =
        std::max(patch_cos_sharp_[in_.patch[f]], patch_cos_sharp_[in_.patch[g]]);
    in_.edge_protected[e] = patch_boundary || dot(fn[f], fn[g]) < cos_theta;
  }
  // Dihedral θ between the two faces (the wedge's opening on its thin side):
  // cos θ = −N(f)·N(g); acute when θ < kAcuteDeg.
  in_.edge_acute.assign(ne, 0);
  for (std::size_t e = 0; e < ne; ++e)
    if (in_.edge_protected[e]) {
      const auto [f, g] = in_.edge_faces[e];
      in_.edge_acute[e] = -dot(fn[f], fn[g]) > std::cos(kAcuteDeg * kPi / 180.0);
    }
  // Smooth regions: connected across unprotected edges (co-smoothness, §3.2.3 C1).
  std::vector<std::uint32_t> parent(nt);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t e = 0; e < ne; ++e)
    if (!in_.edge_protected[e]) {
      const std::uint32_t a = find(in_.edge_faces[e][0]), b = find(in_.edge_faces[e][1]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  in_.region.assign(nt, 0);
  std::vector<std::uint32_t> root_region(nt, kNone);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t r = find(static_cast<std::uint32_t>(t));
    if (root_region[r] == kNone) {
      root_region[r] = in_.region_count++;
      in_.region_patch.push_back(in_.patch[t]);
    }
    in_.region[t] = root_region[r];
  }
  in_.tri_edges.resize(nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i)
      in_.tri_edges[t][i] =
          in_.edge_index.at(edge_key(in_.triangles[t][i], in_.triangles[t][(i + 1) % 3]));
  in_.region_wraps.assign(in_.region_count, 0);
  for (std::size_t e = 0; e < ne; ++e)
    if (in_.edge_protected[e] &&
        in_.region[in_.edge_faces[e][0]] == in_.region[in_.edge_faces[e][1]])
      in_.region_wraps[in_.region[in_.edge_faces[e][0]]] = 1;
  // Protected vertices (§4.1.1): three or more protected edges, or two that
  // meet at a sharp turn; a single protected edge ending in a vertex (a
  // crease that fades out) is protected too, since no edge sphere chain can
  // run through it.
  const std::size_t nv = in_.points.size();
  std::vector<std::vector<std::uint32_t>> vprot(nv);
  in_.vertex_regions.assign(nv, {});
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) in_.vertex_regions[in_.triangles[t][i]].push_back(in_.region[t]);
  for (auto& v : in_.vertex_regions) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  for (std::size_t e = 0; e < ne; ++e)
    if (in_.edge_protected[e]) {
      vprot[in_.edges[e][0]].push_back(static_cast<std::uint32_t>(e));
      vprot[in_.edges[e][1]].push_back(static_cast<std::uint32_t>(e));
    }
  in_.corner.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    const auto& pe = vprot[v];
    if (pe.size() >= 3 || pe.size() == 1) {
      in_.corner[v] = 1;
    } else if (pe.size() == 2) {
      auto other = [&](std::uint32_t e) {
        return in_.edges[e][0] == v ? in_.edges[e][1] : in_.edges[e][0];
      };
      const Vec3 u1 = normalized(in_.points[other(pe[0])] - in_.points[v]);
      const Vec3 u2 = normalized(in_.points[other(pe[1])] - in_.points[v]);
      // Turn angle = π − angle(u1, u2); sharp when it exceeds the smallest
      // threshold of the patches around the vertex.
      double cos_theta = -1;
      for (std::uint32_t e : pe)
        for (std::uint32_t f : in_.edge_faces[e])
          cos_theta = std::max(cos_theta, patch_cos_sharp_[in_.patch[f]]);
      const double cos_turn = -dot(u1, u2);
      if (cos_turn < cos_theta) in_.corner[v] = 1;
    }
  }
  in_.vertex_acute.assign(nv, 0);
  const double cos_acute = std::cos(kAcuteDeg * kPi / 180.0);
  for (std::size_t v = 0; v < nv; ++v) {
    const auto& pe = vprot[v];
    auto dir = [&](std::uint32_t e) {
      const std::uint32_t o = in_.edges[e][0] == v ? in_.edges[e][1] : in_.edges[e][0];
      return normalized(in_.points[o] - in_.points[v]);
    };
    for (std::size_t a = 0; a < pe.size() && !in_.vertex_acute[v]; ++a) {
      if (in_.edge_acute[pe[a]]) in_.vertex_acute[v] = 1;
      for (std::size_t b = a + 1; b < pe.size() && in_.corner[v]; ++b)
        if (dot(dir(pe[a]), dir(pe[b])) > cos_acute) in_.vertex_acute[v] = 1;
    }
  }
  for (std::size_t v = 0; v < nv; ++v) in_.any_acute = in_.any_acute || in_.vertex_acute[v];
  in_.tree.build(in_.points, in_.triangles);
}

void RefinerState::build_mesh() {
  const std::size_t nv = in_.points.size(), nt = in_.triangles.size();
  for (std::size_t v = 0; v < nv; ++v)
    mesh_.add_vertex(in_.points[v], Mesh::input_vertex, static_cast<std::uint32_t>(v), 0.0,
                     in_.vertex_regions[v]);
  std::unordered_map<std::uint64_t, std::uint32_t> first_half;
  first_half.reserve(nt * 2);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t id = mesh_.add_triangle(in_.patch[t], in_.region[t]);
    mesh_.tris[id] = in_.triangles[t];
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = in_.triangles[t][i], b = in_.triangles[t][(i + 1) % 3];
      const std::uint32_t h = id * 3 + i;
      const std::uint64_t k = edge_key(a, b);
      auto it = first_half.find(k);
      if (it == first_half.end())
        first_half.emplace(k, h);
      else
        mesh_.link(h, it->second);
      mesh_.prot[h] = in_.edge_protected[in_.edge_index.at(k)];
      mesh_.vtri[a] = id;
    }
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (mesh_.vtri[v] == kNone)
      mesh_.vtri[v] = 0;  // isolated input point: never part of a triangle
  radius_.assign(nv, 0.0);
  condition_.assign(nv, LimitingCondition::sizing);
}

Vec3 RefinerState::project_to_region(const Vec3& p, std::uint32_t region,
                                     std::uint32_t* triangle) const {
  const auto hit = in_.tree.closest(p, [&](std::uint32_t t) { return in_.region[t] == region; });
  if (triangle) *triangle = hit.triangle;
  return hit.triangle == kNone ? p : hit.point;
}

void RefinerState::locate_face_vertices() {
  parallel(mesh_.pos.size(), [&](std::size_t v) {
    if (mesh_.kind[v] != Mesh::face_vertex) return;
    std::uint32_t f = kNone;
    project_to_region(mesh_.pos[v], mesh_.host[v], &f);
    mesh_.on_tri[v] = f;
  });
}

void RefinerState::smooth_surface(IterationReport& rep) {
  if (config_.limits.smoothing_iterations <= 0 || smoothing_suspended_) return;
  const auto t0 = Clock::now();
  if (!smoother_) {
    SmoothingPLC plc;
    plc.points = &in_.points;
    plc.triangles = &in_.triangles;
    plc.region = &in_.region;
    plc.edges = &in_.edges;
    plc.tree = &in_.tree;
    plc.region_count = in_.region_count;
    plc.diagonal = diagonal_;
    smoother_ = std::make_unique<SurfaceSmoother>(plc);
  }
  static_assert(sizeof(Mesh::Kind) == 1 && int(Mesh::edge_vertex) == int(kEdgeVertex) &&
                    int(Mesh::face_vertex) == int(kFaceVertex) &&
                    int(Mesh::input_vertex) == int(kInputVertex),
                "smoothing.h reads Mesh::kind as bytes");
  SmoothingSurface s;
  s.pos = &mesh_.pos;
  s.param = &mesh_.param;
  s.kind = reinterpret_cast<const std::uint8_t*>(mesh_.kind.data());
  s.host = &mesh_.host;
  s.tris = &mesh_.tris;
  s.adj = &mesh_.adj;
  s.prot = &mesh_.prot;
  s.vtri = &mesh_.vtri;
  s.radius = &radius_;  // the previous iteration's (new vertices have none yet)
  SmoothingParams params;
  params.sweeps = config_.limits.smoothing_iterations;
  params.deep_coverage_alpha = config_.deep_coverage_alpha;
  SmoothingReport sr;
  arena_.execute([&] { sr = smoother_->smooth(s, params); });
  rep.smoothed_vertices = sr.moved;
  if (sr.moved > 0) locate_face_vertices();
  rep.seconds_smooth = seconds_since(t0);
}

bool RefinerState::retry_without_smoothing() {
  if (config_.limits.smoothing_iterations <= 0 || smoothing_suspended_) return false;
  smoothing_suspended_ = true;
  iteration_base_ = iteration_;
  mesh_ = initial_mesh_;
  initial_mesh_ = Mesh{};
  radius_.assign(mesh_.pos.size(), 0.0);
  condition_.assign(mesh_.pos.size(), LimitingCondition::sizing);
  best_bad_ = SIZE_MAX;
  since_best_ = 0;
  converged_ = false;
  finished = false;
  stop_reason.clear();
  return true;
}

// Local co-smoothness (thesis §3.2.3 C1: every point of b_i ∩ T "can be
// reached from p_i without crossing a sharp feature"; §2.5.1). Everywhere
// else the refiner reads co-smooth as "on a common smooth region", which is
// exact when every protected edge separates two regions. A crease that fades
// out inside a region (fandisk: the chain from input vertex 112 ends in a
// vertex with one protected edge) leaves the same region on both of its
// sides, so region identity calls the two sides co-smooth and C1/C2 stop
// separating spheres across a 90° crease. Measured on fandisk (97 of 722
// protected edges wrap, all in one region): every vertex within 2e-5 of the
// 19° corner at vertex 112 had only region 0, radii fell to 1e-6 (C3, C4,
// shrunk) and 15 triangles stayed uncovered after 42 iterations.
// Here the walk starts at the input triangles that contain p_v and crosses
// only unprotected input edges that pass through the ball B(p_v, r); a
// triangle of a wrapping region that meets the ball but is not reached is not
// co-smooth with p_v, and r is limited to its distance (C1). The walk is
// repeated in the smaller ball (a path may have left it). Only vertices of
// wrapping regions pay for this (6.7% of fandisk's refinement time, perf).
// With it fandisk converges (38 / 42 iterations, default / halved sizing), but
// next to the 19° corner radii still go down to 3e-6 of the diagonal: edge
// vertices near the corner are C1-limited to ~ρ·sin 19° by the other edge's
// face, the corner's sphere is C3-limited by them, and failing triangles at
// the corner split the corner's protected edges again and again. Measured and
// not kept: refusing closed splits of edges at corners sharper than 60°
// (fandisk stops after 13 iterations with 3 uncovered input-scale triangles,
// nothing left to split); splitting them at power-of-two distances from the
// corner (concentric shells, Shewchuk) — default converges in 23 iterations
// with radii ≥ 4e-5, halved stalls with 6 uncovered.
// The cause was C3, not the splitting: the corner's sphere was held to
// r_edge + L·d by the C1-limited edge spheres, while the triangles at the
// corner need it ≈ d. With the ranked envelope at acute features
// (compute_radii, C3) fandisk converges in 20 / 20 iterations (was 38 / 42)
// with radii ≥ 6.9e-4 of the diagonal (was 3.4e-6).
double RefinerState::local_c1(std::uint32_t v, double r, LocalPatch& lp) const {
  const Vec3& p = mesh_.pos[v];
  const double tol2 = 1e-18 * diagonal_ * diagonal_;  // on the surface (1e-9 × diagonal)
  std::vector<std::pair<std::uint32_t, double>> cand;
  in_.tree.for_each_in_ball(
      p, r,
      [&](std::uint32_t t) {
        const std::uint32_t g = in_.region[t];
        return in_.region_wraps[g] && mesh_.has_region(v, g);
      },
      [&](std::uint32_t t, double d2) {
        cand.push_back({t, d2});
      });
  std::sort(cand.begin(), cand.end());
  lp.reach = r;
  lp.reached.clear();
  lp.anchors.clear();
  for (const auto& [t, d2] : cand)
    if (d2 <= tol2) lp.anchors.push_back(t);
  if (lp.anchors.empty()) return std::numeric_limits<double>::infinity();
  std::vector<std::uint8_t> flag;
  std::vector<std::uint32_t> stack;
  // Marks what the walk reaches inside B(p, R); returns the distance to the
  // closest triangle it does not reach (inf when none).
  auto walk = [&](double R) {
    const double R2 = R * R;
    flag.assign(cand.size(), 0);
    stack.clear();
    for (std::uint32_t k = 0; k < cand.size(); ++k)
      if (cand[k].second <= tol2) {
        flag[k] = 1;
        stack.push_back(k);
      }
    while (!stack.empty()) {
      const std::uint32_t k = stack.back();
      stack.pop_back();
      const std::uint32_t t = cand[k].first;
      for (std::uint32_t e : in_.tri_edges[t]) {
        if (in_.edge_protected[e]) continue;
        const std::uint32_t g =
            in_.edge_faces[e][0] == t ? in_.edge_faces[e][1] : in_.edge_faces[e][0];
        const auto it =
            std::lower_bound(cand.begin(), cand.end(), std::make_pair(g, 0.0),
                             [](const auto& a, const auto& b) { return a.first < b.first; });
        if (it == cand.end() || it->first != g) continue;
        const std::uint32_t kg = static_cast<std::uint32_t>(it - cand.begin());
        if (flag[kg] || !(it->second < R2)) continue;
        const Vec3 x =
            closest_point_on_segment(p, in_.points[in_.edges[e][0]], in_.points[in_.edges[e][1]]);
        if (!(squared_distance(x, p) < R2)) continue;
        flag[kg] = 1;
        stack.push_back(kg);
      }
    }
    double lim2 = std::numeric_limits<double>::infinity();
    for (std::uint32_t k = 0; k < cand.size(); ++k)
      if (!flag[k] && cand[k].second < R2) lim2 = std::min(lim2, cand[k].second);
    return std::sqrt(lim2);
  };
  double limit = walk(r);
  for (std::uint32_t k = 0; k < cand.size(); ++k)
    if (flag[k]) lp.reached.push_back(cand[k].first);
  for (int round = 0; round < 3 && limit < r; ++round) {
    const double smaller = walk(limit);
    if (!(smaller < limit)) break;
    limit = smaller;
  }
  return limit;
}

// C2 across a crease of a wrapping region: i and j (co-smooth by region) are
// apart when one lies inside the other's walk ball but none of the input
// triangles that contain it was reached. Symmetric in i and j, so the
// pairwise C2 rule below stays consistent.
bool RefinerState::locally_apart(std::uint32_t i, std::uint32_t j, double d2,
                                 const std::vector<LocalPatch>& local) const {
  for (std::uint32_t k = 0; k < mesh_.region_count[i]; ++k) {
    const std::uint32_t g = mesh_.region_pool[mesh_.region_begin[i] + k];
    if (!in_.region_wraps[g] && mesh_.has_region(j, g)) return false;  // truly co-smooth
  }
  auto apart_from = [&](std::uint32_t a, std::uint32_t b) {
    const LocalPatch &la = local[a], &lb = local[b];
    if (la.anchors.empty() || lb.anchors.empty() || !(d2 < la.reach * la.reach)) return false;
    for (std::uint32_t t : lb.anchors)
      if (std::binary_search(la.reached.begin(), la.reached.end(), t)) return false;
    return true;
  };
  return apart_from(i, j) || apart_from(j, i);
}

// §4.2.1. Every radius depends on vertex positions only (not on the
// connectivity), so it is recomputed from scratch each iteration.
void RefinerState::compute_radii() {
  const std::size_t n = mesh_.pos.size();
  radius_.assign(n, 0.0);
  condition_.assign(n, LimitingCondition::sizing);
  tree_.build(mesh_.pos);
  const double alpha = config_.deep_coverage_alpha, L = config_.lipschitz;
  // Vertices that are not part of any triangle (isolated input points) get no sphere.
  std::vector<std::uint8_t> used(n, 0);
  for (const auto& tr : mesh_.tris)
    for (std::uint32_t v : tr) used[v] = 1;
  // Vertices on a wrapping region (local co-smoothness, local_c1).
  std::vector<std::uint8_t> wrapping(n, 0);
  bool any_wrapping = false;
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = 0; k < mesh_.region_count[i]; ++k)
      if (in_.region_wraps[mesh_.region_pool[mesh_.region_begin[i] + k]]) {
        wrapping[i] = 1;
        any_wrapping = true;
      }
  std::vector<LocalPatch> local(any_wrapping ? n : 0);
  parallel(n, [&](std::size_t i) {
    if (!used[i]) return;
    const Vec3& p = mesh_.pos[i];
    const auto vi = static_cast<std::uint32_t>(i);
    double r = std::numeric_limits<double>::infinity();
    for (std::uint32_t k = 0; k < mesh_.region_count[i]; ++k)
      r = std::min(r,
                   patch_sizing_[in_.region_patch[mesh_.region_pool[mesh_.region_begin[i] + k]]]);
    LimitingCondition c = LimitingCondition::sizing;
    // C1 (§3.2.3, §4.2.1): no surface point that is not co-smooth with p_i
    // (a triangle of a region p_i is not on) may lie inside the sphere. For
    // vertices on protected edges and corners this is the looser rule of
    // §4.2.1: only regions that p_i does not touch count.
    const auto hit = in_.tree.closest(
        p, [&](std::uint32_t t) { return !mesh_.has_region(vi, in_.region[t]); }, r * r);
    if (hit.triangle != kNone && std::sqrt(hit.sqdist) < r) {
      r = std::sqrt(hit.sqdist);
      c = LimitingCondition::C1;
    }
    // C4 (§3.2.3, VoroCrust's definition with (1 − α)): no other vertex may be
    // α-deeply covered, i.e. lie inside the concentric sphere of radius
    // (1 − α)·r_i; so r_i ≤ d_nn / (1 − α). (§4.2.1 writes (1 + α)·d instead;
    // both are ≈ 1.1·d for α = 0.1, the (1 − α) form is the one the sampling
    // theory of §3.2.3 states.)
    const auto nn = tree_.nearest(p, [&](std::uint32_t j) { return j != vi && used[j]; });
    if (nn.first != kNone) {
      const double lim = std::sqrt(nn.second) / (1.0 - alpha);
      if (lim < r) {
        r = lim;
        c = LimitingCondition::C4;
      }
    }
    if (wrapping[i]) {
      const double lim = local_c1(vi, r, local[i]);
      if (lim < r) {
        r = lim;
        c = LimitingCondition::C1;
      }
    }
    radius_[i] = r;
    condition_[i] = c;
  });
  // C2: spheres of vertices that are not co-smooth must not overlap. Pairwise
  // and symmetric without knowing the other's final radius: r_i ≤ max(d − r_j, d/2)
  // with the radii before this step; for any pair the two limits sum to ≤ d.
  tree_.refit(radius_);
  std::vector<double> r1 = radius_;
  parallel(n, [&](std::size_t i) {
    if (!used[i]) return;
    const auto vi = static_cast<std::uint32_t>(i);
    double r = radius_[i];
    tree_.for_each_sphere_near(mesh_.pos[i], radius_[i], radius_, [&](std::uint32_t j, double d2) {
      if (j == vi || !used[j]) return;
      if (mesh_.co_smooth(vi, j) &&
          !(wrapping[i] && wrapping[j] && locally_apart(vi, j, d2, local)))
        return;
      const double d = std::sqrt(d2);
      r = std::min(r, std::max(d - radius_[j], 0.5 * d));
    });
    if (r < radius_[i]) {
      r1[i] = r;
      condition_[i] = LimitingCondition::C2;
    }
  });
  radius_.swap(r1);
  // Tie-breaking: grids of equal spheres on a plane are co-circular (four
  // vertices on one power circle), so a seed lies exactly on the fourth
  // sphere and no flip can help; the shrinking then creeps through the whole
  // grid in tiny steps (measured: 19 s of the first iteration on a 100 000-
  // triangle box). Lowering each radius by a deterministic pseudo-random
  // fraction below 1e-4 makes the weights generic: the power flips then pick
  // the regular triangulation of the perturbed weights, whose seeds clear the
  // fourth sphere by ~1e-5 r², well above the coverage margin μ = 1e-6.
  const std::uint64_t seed = config_.random_seed;
  // (Before C3, so that the envelope stays exactly L-Lipschitz.)
  parallel(n, [&](std::size_t i) {
    std::uint64_t z = (static_cast<std::uint64_t>(i) + 1) * 0x9E3779B97F4A7C15ull ^ seed;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    const double u = static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
    radius_[i] *= 1.0 - kTieBreak * u;
  });
  // C3 for ALL pairs (the thesis checks only the nearest sphere, §3.2.3):
  // r_i = min_j (r_j + L·d_ij), the lower envelope of L-cones, is L-Lipschitz
  // and never larger than before, so C1, C2, C4 still hold.
  //
  // Except at acute features (kAcuteDeg: a wedge between two walls, or two
  // protected edges meeting at a sharp corner), where the protected sphere
  // takes the cones of lower-ranked spheres (edge vertex < corner, face
  // vertex < edge vertex) with the slope kAcuteLipschitz instead of L. This
  // is VoroCrust's order (§3.2.3: corners, then edges, then facets are
  // sampled, "the spheres of protected features influence the radii of
  // later-inserted surface spheres, not vice versa"), which the symmetric
  // envelope lost. Why it matters at acute features: a face vertex at
  // distance y from an edge of dihedral θ gets r ≈ y·sin(θ/2) from C2 (its
  // mirror image on the other wall), so the two edge spheres of a triangle
  // (e, e', f) must reach to ≈ y·(1 − sin(θ/2)) from the edge for the triplet
  // to meet, while the symmetric envelope caps them at ≈ y·(sin(θ/2) + L):
  // infeasible below θ ≈ 29° for L = 0.5, and at 45° the margin was too thin
  // for the insertion to find (measured: refine_corner_test building_45deg
  // stalled with radii falling to 2.6e-4 and 2 410 uncovered triangles after
  // 37 iterations; face vertices next to the vertical edges had r/y = 0.37-
  // 0.38 = sin 22.5° (C2), the edge vertices C3 or C4 just below the reach
  // their triangles needed). The same holds for a corner between two
  // protected edges at angle β: its edge neighbours get r ≈ x·sin β from C4,
  // the corner sphere needs ≈ x (water_5deg; fandisk's 19° corner at input
  // vertex 112, whose radii fell to 3.4e-6 of the diagonal). A slope below 1
  // still keeps one sphere from containing the other (Fig. 3.4c), and the
  // lower-ranked sphere keeps the full L-envelope (r_f ≤ r_e + L·d). Slopes:
  // 0.75 leaves water_5deg at the radius floor (33 uncovered), 0.9 and ∞
  // (ignoring the lower-ranked cones) converge on the same cases. Measured
  // with it and not kept: C4 ranked the same way (lower-ranked vertices do
  // not limit an acute sphere): building_45deg in 19 iterations instead of
  // 26, building_19deg still stalls (3 430 uncovered); no Ruppert
  // encroachment at acute edges: building_45deg stalls again (2 144
  // uncovered), building_19deg explodes (128 k triangles, 38 iterations).
  tree_.refit(radius_);
  const double L_acute = std::max(L, kAcuteLipschitz);
  std::vector<std::uint8_t> rank(n, 2), acute(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (mesh_.kind[i] == Mesh::input_vertex && in_.corner[mesh_.host[i]])
      rank[i] = 0;
    else if (mesh_.region_count[i] > 1)
      rank[i] = 1;
    if (mesh_.kind[i] == Mesh::input_vertex)
      acute[i] = in_.vertex_acute[mesh_.host[i]];
    else if (mesh_.kind[i] == Mesh::edge_vertex)
      acute[i] = in_.edge_acute[mesh_.host[i]];
  }
  parallel(n, [&](std::size_t i) {
    if (!used[i]) return;
    const auto vi = static_cast<std::uint32_t>(i);
    const double env = acute[i]
                           ? tree_.lipschitz_envelope(
                                 mesh_.pos[i], vi, L,
                                 [&](std::uint32_t j) { return rank[j] > rank[i] ? L_acute : L; },
                                 radius_, radius_[i])
                           : tree_.lipschitz_envelope(mesh_.pos[i], vi, L, radius_, radius_[i]);
    r1[i] = env;
    if (env < radius_[i]) condition_[i] = LimitingCondition::C3;
  });
  radius_.swap(r1);
}

double RefinerState::corner_cos(std::uint32_t v, const Vec3& n, std::uint32_t region) const {
  double best = -1, any = -1;
  bool in_region = false;
  auto consider = [&](std::uint32_t f) {
    const double c = dot(n, in_.face_normal[f]);
    any = std::max(any, c);
    if (in_.region[f] == region) {
      best = std::max(best, c);
      in_region = true;
    }
  };
  switch (mesh_.kind[v]) {
    case Mesh::face_vertex:
      return mesh_.on_tri[v] == kNone ? 1.0 : dot(n, in_.face_normal[mesh_.on_tri[v]]);
    case Mesh::edge_vertex:
      for (std::uint32_t f : in_.edge_faces[mesh_.host[v]]) consider(f);
      break;
    case Mesh::input_vertex:
      for (std::uint32_t k = in_.vface_begin[v]; k < in_.vface_begin[v + 1]; ++k)
        consider(in_.vface[k]);
      break;
  }
  return in_region ? best : any;
}

double RefinerState::surface_cos(
    const Vec3& a, const Vec3& b, const Vec3& c,
    std::initializer_list<std::pair<std::uint32_t, std::uint32_t>> corners,
    std::uint32_t region) const {
  const Vec3 nn = triangle_normal(a, b, c);
  const double len = length(nn);
  if (!(len > 0)) return -1;
  const Vec3 n = nn / len;
  double worst = 1;
  for (const auto& [v, f] : corners)
    worst = std::min(worst, v != kNone ? corner_cos(v, n, region)
                                       : (f == kNone ? 1.0 : dot(n, in_.face_normal[f])));
  return worst;
}

double RefinerState::surface_cos(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                                 std::uint32_t region) const {
  return surface_cos(mesh_.pos[a], mesh_.pos[b], mesh_.pos[c], {{a, kNone}, {b, kNone}, {c, kNone}},
                     region);
}

// Faithfulness to the input surface (§4.2.3, issue 3). Measured on the
// stepped wall of Delft LoD1.2 at (49.8, −57.7) (refine_curved_test,
// Delft/RefineCurved.*step*): a rounded step of 3 cm facets 13.43 m tall
// (curvature radius ≈ 0.47 m) whose roof and footprint outlines differ, so
// its first strips are twisted (16°, 13°, 7° between neighbouring
// triangles, about 30° over 0.3 m). Refined triangles there spanned the
// step: by iteration 15 a 0.57 m chord carried triangles whose normals were
// 75° and 125° from the wall's, 0.24 m tall bands lying across it; the
// midpoints and power centres of their splits, projected onto the surface,
// lay behind the chord, so the splits folded the refined surface over
// itself (21 folded triangles by iteration 23); folded triangles cannot be
// covered, their splits piled vertices next to each other (pairs 40 µm
// apart, C4 radii following them down) and the refinement cascaded to the
// triangle limit (101 uncovered at iteration 15, 281 691 of 319 952 at 35;
// on the assembled Delft domain 764 884 of 1 375 010 there, the region the
// README names). The orientation tests that were there are relative (to the
// sum of the old normals, between the two new triangles, the inserted point
// inside the old triangle) and cannot see a drift that builds up over many
// steps, so each operation is now checked against the input surface itself:
// - a flip keeps both new triangles within the patch's sharp angle of the
//   input surface at every corner, or at least makes them more faithful than
//   the two it replaces (so that it can still repair them);
// - a split (insertion or bisection) keeps every new triangle within twice
//   the sharp angle of the input surface at its corners (and never lets it
//   fold over: at most 90°), unless the triangle it replaces was already
//   further off; a refused insertion falls back to bisection, a refused
//   bisection is tried across its strip of needles (bisect_across, in split)
//   and else left for the neighbours' splits and the flips. A split may
//   go beyond the sharp angle because inserting into a fan of needles must
//   make needles that the flips then remove.
// Both rules are needed. Measured on the step (iterations / triangles at
// convergence, default and halved sizing): only the flips checked:
// stagnation with 16 321 uncovered; only the splits (no fold): 589;
// split limit at the sharp angle (30°): stagnation with 240; at 90° (no fold
// only): 18 / 10 294, halved stagnation with 435 uncovered (a row of
// vertices at one height across the step, whose needles' bisections tilted
// 85°); at 75°: 18 / 10 294, 21 / 15 662; at 60° (kept): 18 / 10 320,
// 21 / 15 790; at 45°: 19 / 10 600, 25 / 15 992 (all with the old flatness
// test of the insertion, see split). These outcomes were fragile: with the
// 60° limit computed as 2c² − 1 (a few ulps from 0.5) instead of read as
// 0.5, halved sizing stagnated with 110 uncovered triangles; without the
// flatness test it converges (19 / 9 806, 19 / 14 402).
// They stay fragile: the tie-break seed (CaseConfig::random_seed) alone
// decides convergence. Over seeds 1–9 at 1, 0.5, 0.25 and 14.7 × the
// automatic area (14.7: about the assembled Delft domain's 82.3 m²) the 60°
// limit stalls in 4 of the 36 runs with bisect_across (see split; halved
// seeds 5 and 9, quarter seed 1, 14.7 × seed 5; without it also default
// seeds 3, 4, 6 and halved seed 6). Halved seed 5: a tent of two 43°
// triangles across the step over a 0.46 m chord, made by one bisection
// within 60°, with the wall's vertices behind the chord, so every later
// bisection there projected next to one of them and was skipped. Measured
// and not kept: a limit of 30°, 37.5° or 45° (with bisect_across) converges
// in all 36 runs (on average 21.3 / 21.0 / 21.1 iterations, 15 730 /
// 14 848 / 14 249 triangles; 60°: 20.5 / 13 578 over the 32 that converge),
// but at 30° and 45° joint.off's Voronoi mesh gets a face of skewness 4.07
// (checkMesh's limit is 4, e2e_mesh.plc_joint; 3.60 at 60°, 3.77 at 37.5°),
// and at 37.5° the assembled Delft LoD1.2 domain stalls on the step again
// (15 uncovered triangles in 6 regions around (49.74, −57.77, 5.2); at 45°
// and 60° none).
bool RefinerState::flip_keeps_surface(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                                      std::uint32_t d, std::uint32_t region,
                                      std::uint32_t patch) const {
  const double after = std::min(surface_cos(c, a, d, region), surface_cos(d, b, c, region));
  if (after >= patch_cos_sharp_[patch]) return true;
  const double before = std::min(surface_cos(a, b, c, region), surface_cos(b, a, d, region));
  return after > before;
}

bool RefinerState::insertion_keeps_surface(std::uint32_t T, const Vec3& p, std::uint32_t f) const {
  const auto& q = mesh_.tris[T];
  const std::uint32_t region = mesh_.tri_region[T];
  const double limit =
      std::min(split_cos_limit(mesh_.tri_patch[T]), surface_cos(q[0], q[1], q[2], region));
  for (int e = 0; e < 3; ++e) {
    const std::uint32_t u = q[e], v = q[(e + 1) % 3];
    if (surface_cos(mesh_.pos[u], mesh_.pos[v], p, {{u, kNone}, {v, kNone}, {kNone, f}}, region) <
        limit)
      return false;
  }
  return true;
}

bool RefinerState::bisection_keeps_surface(std::uint32_t h, const Vec3& p, std::uint32_t f) const {
  const std::uint32_t g = mesh_.adj[h];
  const std::uint32_t a = mesh_.vertex(h), b = mesh_.vertex_to(h), c = mesh_.opposite(h),
                      d = mesh_.opposite(g);
  const std::uint32_t region = mesh_.tri_region[h / 3];
  const double limit = std::min({split_cos_limit(mesh_.tri_patch[h / 3]),
                                 surface_cos(a, b, c, region), surface_cos(b, a, d, region)});
  const Vec3 &pa = mesh_.pos[a], &pb = mesh_.pos[b], &pc = mesh_.pos[c], &pd = mesh_.pos[d];
  const std::pair<std::uint32_t, std::uint32_t> M{kNone, f};
  return surface_cos(pa, p, pc, {{a, kNone}, M, {c, kNone}}, region) >= limit &&
         surface_cos(p, pb, pc, {M, {b, kNone}, {c, kNone}}, region) >= limit &&
         surface_cos(pb, p, pd, {{b, kNone}, M, {d, kNone}}, region) >= limit &&
         surface_cos(p, pa, pd, {M, {a, kNone}, {d, kNone}}, region) >= limit;
}

// Power flips (regular triangulation, weights r², thesis §2.2.2): on a planar
// region a coplanar vertex q covers a seed of triangle t exactly when q
// violates t's empty-power-circle test, so the regular triangulation has no
// covered seeds there without shrinking. Protected edges are never flipped.
std::size_t RefinerState::flip_to_regular() {
  const std::size_t nh = mesh_.tris.size() * 3;
  std::deque<std::uint32_t> queue;
  std::vector<std::uint8_t> queued(nh, 0);
  for (std::uint32_t h = 0; h < nh; ++h)
    if (!mesh_.prot[h] && h < mesh_.adj[h]) {
      queue.push_back(h);
      queued[h] = 1;
    }
  auto violation = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    // > 0 when d lies inside the power circle of (a, b, c).
    const TripletIntersection x = intersect_triplet(mesh_.pos[a], radius_[a], mesh_.pos[b],
                                                    radius_[b], mesh_.pos[c], radius_[c]);
    if (!x.valid) return std::numeric_limits<double>::infinity();
    return x.power - (squared_distance(x.center, mesh_.pos[d]) - radius_[d] * radius_[d]);
  };
  std::size_t flips = 0;
  const std::size_t max_flips = 10 * nh + 1000;
  while (!queue.empty() && flips < max_flips) {
    std::uint32_t h = queue.front();
    queue.pop_front();
    queued[h] = 0;
    if (mesh_.prot[h]) continue;
    const std::uint32_t g = mesh_.adj[h];
    const std::uint32_t a = mesh_.vertex(h), b = mesh_.vertex_to(h), c = mesh_.opposite(h),
                        d = mesh_.opposite(g);
    if (c == d) continue;
    const Vec3 &pa = mesh_.pos[a], &pb = mesh_.pos[b], &pc = mesh_.pos[c], &pd = mesh_.pos[d];
    const Vec3 n1 = triangle_normal(pa, pb, pc), n2 = triangle_normal(pb, pa, pd);
    const Vec3 m1 = triangle_normal(pc, pa, pd), m2 = triangle_normal(pd, pb, pc);
    const double scale2 = std::max({squared_distance(pa, pb), squared_distance(pc, pd)});
    const Vec3 ns = normalized(n1) + normalized(n2);
    // The new triangles must be proper and keep the orientation (convex quad
    // in the surface), and not bend more than the patch lets an edge bend.
    if (!(length(m1) > 1e-10 * scale2 && length(m2) > 1e-10 * scale2)) continue;
    if (!(dot(m1, ns) > 0 && dot(m2, ns) > 0)) continue;
    if (dot(normalized(m1), normalized(m2)) < patch_cos_sharp_[mesh_.tri_patch[h / 3]]) continue;
    // On a curved region a midpoint projected onto the surface lies off the
    // chord of its split edge; the power test in 3D may then flip the chord
    // back in, leaving a triangle with an angle near 180° whose longest edge
    // runs "under" that vertex (measured on joint.off: the next split of the
    // chord projected onto the existing vertex, duplicate vertices, zero C4
    // radii). No flip may create an angle above 150° that was not there.
    const double worst_new = std::min(min_corner_cos(pc, pa, pd), min_corner_cos(pd, pb, pc));
    if (worst_new < -0.866 &&
        worst_new < std::min(min_corner_cos(pa, pb, pc), min_corner_cos(pb, pa, pd)))
      continue;
    const double tol = 1e-12 * scale2;
    const double v_old = std::max(violation(a, b, c, d), violation(b, a, d, c));
    if (!(v_old > tol)) continue;
    const double v_new = std::max(violation(c, a, d, b), violation(d, b, c, a));
    if (!(v_new <= 0)) continue;  // not improving (non-planar quad): leave it to shrinking
    if (mesh_.find_halfedge(c, d) != kNone) continue;
    if (!flip_keeps_surface(a, b, c, d, mesh_.tri_region[h / 3], mesh_.tri_patch[h / 3])) continue;
    mesh_.flip(h);
    ++flips;
    const std::uint32_t t = h / 3, t2 = g / 3;
    for (std::uint32_t k : {t * 3 + 0, t * 3 + 1, t2 * 3 + 0, t2 * 3 + 1}) {
      const std::uint32_t x = std::min(k, mesh_.adj[k]);
      if (!mesh_.prot[x] && !queued[x]) {
        queued[x] = 1;
        queue.push_back(x);
      }
    }
  }
  return flips;
}

void RefinerState::evaluate_seeds(const std::vector<std::uint32_t>* subset,
                                  std::vector<CoverEvent>& events) {
  const std::size_t nt = mesh_.tris.size();
  if (!subset) {
    seeds_.assign(nt, SeedPair{});
    seed_valid_.assign(nt, 0);
    cover_.assign(nt, {kNone, kNone});
  }
  auto& cover = cover_;
  tree_.refit(radius_);
  const double pad = kCoverMargin * (*std::max_element(radius_.begin(), radius_.end()));
  const std::size_t count = subset ? subset->size() : nt;
  parallel(count, [&](std::size_t k) {
    const std::size_t t = subset ? (*subset)[k] : k;
    seed_valid_[t] = 0;
    cover[t] = {kNone, kNone};
    SeedPair sp;
    if (!seeds_of(static_cast<std::uint32_t>(t), sp)) return;
    sp.triangle = static_cast<std::uint32_t>(t);
    seeds_[t] = sp;
    seed_valid_[t] = 1;
    const auto& tr = mesh_.tris[t];
    for (int side = 0; side < 2; ++side) {
      const Vec3& s = side == 0 ? sp.inside : sp.outside;
      double deepest = std::numeric_limits<double>::infinity();
      std::uint32_t who = kNone;
      // Query a touch beyond the radii so that "on the sphere" (within the
      // margin μ) counts as covered too.
      tree_.for_each_sphere_near(s, pad, radius_, [&](std::uint32_t q, double d2) {
        if (q == tr[0] || q == tr[1] || q == tr[2] || !covers(q, s)) return;
        const double rel = d2 / (radius_[q] * radius_[q]);
        if (rel < deepest || (rel == deepest && q < who)) {
          deepest = rel;
          who = q;
        }
      });
      if (who != kNone && covers(who, s)) cover[t][side] = who;
    }
  });
  events.clear();
  for (std::uint32_t t = 0; t < nt; ++t)
    for (std::uint32_t side = 0; side < 2; ++side)
      if (cover[t][side] != kNone) events.push_back({t, side, cover[t][side]});
}

// §4.2.2: for a seed s of triangle (i, j, k) covered by sphere q, shrink the
// one sphere of the quartet that needs the least: q to |s − p_q|, or a triplet
// vertex m to the distance from p_m to the nearer intersection point of the
// other three spheres (where the moving seed leaves sphere q).
std::vector<std::uint32_t> RefinerState::shrink(const std::vector<CoverEvent>& events,
                                                std::vector<std::uint8_t>& shrunk,
                                                std::size_t& newly_shrunk) {
  std::vector<std::uint32_t> changed;
  const double floor_r = config_.limits.min_radius_relative * diagonal_;
  for (const CoverEvent& ev : events) {
    SeedPair sp;
    if (!seeds_of(ev.triangle, sp)) continue;
    const Vec3 s = ev.side == 0 ? sp.inside : sp.outside;
    const std::uint32_t q = ev.sphere;
    if (!covers(q, s)) continue;
    const auto& tr = mesh_.tris[ev.triangle];
    std::uint32_t best = kNone;
    double best_new = 0, best_cost = std::numeric_limits<double>::infinity();
    bool best_keeps = false;
    auto consider = [&](std::uint32_t m, double r_new, bool keeps) {
      if (!(r_new >= floor_r) || !(r_new < radius_[m])) return;
      const double cost = radius_[m] - r_new;
      // Prefer shrinks that keep the triangle's triplet meeting (A).
      if ((keeps && !best_keeps) || (keeps == best_keeps && cost < best_cost)) {
        best = m;
        best_new = r_new;
        best_cost = cost;
        best_keeps = keeps;
      }
    };
    consider(q, distance(s, mesh_.pos[q]) * kShrinkFactor, true);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t m = tr[k], o1 = tr[(k + 1) % 3], o2 = tr[(k + 2) % 3];
      const TripletIntersection x = intersect_triplet(mesh_.pos[o1], radius_[o1], mesh_.pos[o2],
                                                      radius_[o2], mesh_.pos[q], radius_[q]);
      if (!x.meets()) continue;
      const Vec3 c1 = x.center + x.normal * x.half_gap(), c2 = x.center - x.normal * x.half_gap();
      const Vec3 s2 = squared_distance(c1, s) <= squared_distance(c2, s) ? c1 : c2;
      const double r_new = distance(s2, mesh_.pos[m]) * kShrinkFactor;
      if (!(r_new < radius_[m])) continue;
      const double old = radius_[m];
      radius_[m] = r_new;
      SeedPair np;
      const bool keeps = seeds_of(ev.triangle, np);
      const bool resolved = !keeps || !covers(q, ev.side == 0 ? np.inside : np.outside);
      radius_[m] = old;
      if (resolved) consider(m, r_new, keeps);
    }
    if (best == kNone) {
      // Every candidate would fall below the radius floor: this region
      // cannot converge at this resolution.
      condition_[q] = LimitingCondition::floor;
      continue;
    }
    radius_[best] = best_new;
    condition_[best] = LimitingCondition::shrunk;
    changed.push_back(best);
    if (!shrunk[best]) {
      shrunk[best] = 1;
      ++newly_shrunk;
    }
  }
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  return changed;
}

std::size_t RefinerState::split(const std::vector<std::uint32_t>& bad_triangles,
                                const std::vector<std::uint32_t>& open_edges,
                                std::size_t& split_protected) {
  // Edges to split, in a fixed order: the longest edge of each failing
  // triangle (longest-edge bisection keeps the angles bounded, Rivara), and
  // each protected edge whose end spheres do not overlap (§4.2.3).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> todo;
  std::unordered_set<std::uint64_t> seen;
  const double min_edge = 4.0 * config_.limits.min_radius_relative * diagonal_;
  auto add = [&](std::uint32_t h) {
    const std::uint32_t u = mesh_.vertex(h), v = mesh_.vertex_to(h);
    if (distance(mesh_.pos[u], mesh_.pos[v]) < min_edge) return;
    if (seen.insert(edge_key(u, v)).second) todo.push_back({u, v});
  };
  for (std::uint32_t h : open_edges) add(h);
  split_pos_ = mesh_.pos;
  split_tree_.build(split_pos_);
  auto nearest_old = [&](const Vec3& p) {
    return std::sqrt(split_tree_.nearest(p, [](std::uint32_t) { return true; }).second);
  };
  std::size_t splits = 0;
  split_protected = 0;
  // Ruppert's rule (Delaunay refinement): a new vertex that would lie inside
  // the diametral ball of a protected edge nearby "encroaches" it; split the
  // protected edge instead. Without this, new vertices creep towards protected
  // edges, their C1 radii (distance to the edge) shrink with them and the
  // refinement cascades there without end (measured on the box domain's
  // vertical edges).
  auto encroached_near = [&](const Vec3& m, std::initializer_list<std::uint32_t> around) {
    for (std::uint32_t w : around) {
      const std::uint32_t t0 = mesh_.vtri[w];
      std::uint32_t t = t0;
      for (int guard = 0; guard < 10000; ++guard) {
        for (std::uint32_t e = 0; e < 3; ++e) {
          const std::uint32_t h = t * 3 + e;
          if (!mesh_.prot[h]) continue;
          const Vec3 &pa = mesh_.pos[mesh_.vertex(h)], &pb = mesh_.pos[mesh_.vertex_to(h)];
          if (squared_distance(m, (pa + pb) * 0.5) < 0.25 * squared_distance(pa, pb)) return h;
        }
        const auto& tr = mesh_.tris[t];
        const int i = tr[0] == w ? 0 : (tr[1] == w ? 1 : 2);
        t = mesh_.adj[t * 3 + (i + 2) % 3] / 3;
        if (t == t0) break;
      }
    }
    return kNone;
  };
  auto encroached = [&](const Vec3& m, std::uint32_t u, std::uint32_t v) {
    return encroached_near(m, {u, v});
  };
  // Failing triangles get a new vertex at the power centre of their three
  // weighted vertices (weights r², thesis §2.2.2; Delaunay refinement à la
  // Chew/Ruppert on the regular triangulation, the direction issue 3 names),
  // no longer at the midpoint of their longest edge. Measured on part.off:
  // longest-edge bisection kept the fans of needle triangles around a vertex
  // (15° angles at input vertex 11, new vertices on rings around it) at
  // every scale, while C4 (r ≤ d_nn / (1 − α), §3.2.3) needs every angle
  // above ≈ 27° for equal spheres to reach the circumcentre
  // (R / ℓ_min = 1 / (2 sin θ_min) ≤ 1.11): the radii followed the shortest
  // edges to the radius floor (22 uncovered, 32 696 triangles). With
  // insertion the power flips remove the needles; part converges in 16
  // iterations with 4 624 triangles. Power centre rather than circumcentre:
  // it is where the three spheres leave the largest gap (π is largest), so
  // the new sphere closes it. Measured before the flatness test below was
  // added, over the 14 shared cases: circumcentres left cube.off (58
  // uncovered), oblong (2), fandisk (70), u (1 383) unconverged; power
  // centres only fandisk (41), u (26) and joint.
  // Insertion is sequential and skips triangles already changed in this
  // pass (and their neighbours), so neighbouring co-circular triangles cannot
  // insert two vertices at (almost) the same point, and the result does not
  // depend on the thread count.
  const std::size_t nt0 = mesh_.tris.size();
  std::vector<std::uint8_t> dirty(nt0, 0);
  auto is_dirty = [&](std::uint32_t t) { return t >= nt0 || dirty[t]; };
  std::vector<std::uint32_t> fallback;
  for (std::uint32_t t : bad_triangles) {
    if (is_dirty(t)) continue;
    const auto& tr = mesh_.tris[t];
    const bool weighted =
        tr[0] < radius_.size() && tr[1] < radius_.size() && tr[2] < radius_.size();
    const TripletIntersection x = intersect_triplet(
        mesh_.pos[tr[0]], weighted ? radius_[tr[0]] : 0.0, mesh_.pos[tr[1]],
        weighted ? radius_[tr[1]] : 0.0, mesh_.pos[tr[2]], weighted ? radius_[tr[2]] : 0.0);
    if (!x.valid) {
      fallback.push_back(t);
      continue;
    }
    const Vec3 c = x.center;
    // Walk from t towards c on the refined surface; a protected edge in the
    // way is encroached (c lies outside the smooth region): split it instead.
    std::uint32_t T = t, hit = kNone;
    bool found = false;
    for (int steps = 0; steps < 256 && !found && hit == kNone; ++steps) {
      const auto& q = mesh_.tris[T];
      const Vec3 n = normalized(triangle_normal(mesh_.pos[q[0]], mesh_.pos[q[1]], mesh_.pos[q[2]]));
      double worst = 0;
      std::uint32_t across = kNone;
      for (std::uint32_t e = 0; e < 3; ++e) {
        const Vec3 &p0 = mesh_.pos[q[e]], &p1 = mesh_.pos[q[(e + 1) % 3]];
        const Vec3 d = p1 - p0;
        const double side = dot(cross(d, c - p0), n) / std::max(length(d), 1e-300);
        if (side < worst) {
          worst = side;
          across = T * 3 + e;
        }
      }
      if (across == kNone)
        found = true;
      else if (mesh_.prot[across])
        hit = across;
      else
        T = mesh_.adj[across] / 3;
    }
    if (hit != kNone) {
      add(hit);
      continue;
    }
    if (!found) {
      fallback.push_back(t);
      continue;
    }
    if (is_dirty(T)) continue;
    const auto q = mesh_.tris[T];
    const std::uint32_t pe = encroached_near(c, {q[0], q[1], q[2]});
    if (pe != kNone) {
      add(pe);
      continue;
    }
    const std::uint32_t region = mesh_.tri_region[T];
    std::uint32_t on_tri = kNone;
    const Vec3 p = project_to_region(c, region, &on_tri);
    double nearest = std::numeric_limits<double>::infinity();
    double shortest = std::numeric_limits<double>::infinity();
    for (std::uint32_t e = 0; e < 3; ++e) {
      nearest = std::min(nearest, distance(p, mesh_.pos[q[e]]));
      shortest = std::min(shortest, distance(mesh_.pos[q[e]], mesh_.pos[q[(e + 1) % 3]]));
    }
    // The projection onto a curved region must stay inside T (it could land
    // on the region's boundary next to an existing vertex, measured on
    // joint.off: duplicate vertices, zero C4 radii).
    bool inside = std::isfinite(p.x + p.y + p.z);
    {
      const Vec3 n = normalized(triangle_normal(mesh_.pos[q[0]], mesh_.pos[q[1]], mesh_.pos[q[2]]));
      for (std::uint32_t e = 0; e < 3 && inside; ++e) {
        const Vec3 &p0 = mesh_.pos[q[e]], &p1 = mesh_.pos[q[(e + 1) % 3]];
        const Vec3 d = p1 - p0;
        inside = dot(cross(d, p - p0), n) / std::max(length(d), 1e-300) > 0.05 * shortest;
      }
    }
    // On a curved region the insertion is only meaningful where its new
    // triangles stay faithful to the surface (insertion_keeps_surface);
    // elsewhere bisection shortens the triangle first. That check replaces
    // a flatness test (projection distance |p − c| at most 0.1 × the nearest
    // corner), added when power centres of triangles spanning joint.off's
    // faceted cylinder, projected far, made the refinement explode: across a
    // crease of angle θ inside a smooth region that test fails at every scale
    // (|p − c| ≈ θ/4 of the triangle), so on Delft's stepped wall (16°
    // creases) no triangle across the creases could take an insertion and
    // their bisections made needles. Without it the stepped wall converges at
    // halved sizing too (19 iterations, 14 402 triangles; with it, stagnation
    // with 110 uncovered), joint.off still converges (17 iterations instead of
    // 16) and its Voronoi mesh's max skewness is 3.60 instead of 3.99.
    if (!inside || !(nearest > 0.05 * shortest) || !insertion_keeps_surface(T, p, on_tri)) {
      fallback.push_back(t);
      continue;
    }
    dirty[T] = 1;
    for (std::uint32_t e = 0; e < 3; ++e) {
      const std::uint32_t nb = mesh_.adj[T * 3 + e] / 3;
      if (nb < nt0) dirty[nb] = 1;
    }
    const std::uint32_t m = mesh_.add_vertex(p, Mesh::face_vertex, region, 0.0, {region});
    mesh_.on_tri[m] = on_tri;
    mesh_.split_face(T, m);
    ++splits;
  }
  for (std::uint32_t t : fallback) {
    std::uint32_t best = t * 3;
    double best_len = -1;
    for (std::uint32_t e = 0; e < 3; ++e) {
      const std::uint32_t h = t * 3 + e;
      const double l = squared_distance(mesh_.pos[mesh_.vertex(h)], mesh_.pos[mesh_.vertex_to(h)]);
      if (l > best_len) {
        best_len = l;
        best = h;
      }
    }
    add(best);
  }
  const double core = 1.0 - config_.deep_coverage_alpha;
  auto on_acute = [&](std::uint32_t v) {
    if (mesh_.kind[v] == Mesh::input_vertex) return in_.vertex_acute[mesh_.host[v]] != 0;
    if (mesh_.kind[v] == Mesh::edge_vertex) return in_.edge_acute[mesh_.host[v]] != 0;
    return false;
  };
  auto in_acute_core = [&](const Vec3& x) {
    bool deep = false;
    tree_.for_each_sphere_near(x, 0.0, radius_, [&](std::uint32_t j, double d2) {
      if (on_acute(j) && d2 < core * core * radius_[j] * radius_[j]) deep = true;
    });
    return deep;
  };
  // Acute features (see compute_radii): a midpoint inside the (1 − α) core of
  // a corner or edge sphere there would cut that sphere by C4 to 1.11× its
  // distance, which uncovers the triangles along the edge; such a split is
  // deferred and done only when nothing else is split in this pass (so the
  // refinement never stops for it). Measured on building_19deg: this was the
  // cascade along its 19° edge (4 597 → 443 uncovered at stagnation, 33 956 →
  // 12 762 triangles); building_45deg converges in 19 iterations instead of
  // 26 with twice the smallest radius; fandisk and every surface without an
  // acute feature are unchanged. Skipping such splits instead stalled
  // water_5deg_halved (nothing left to split); moving the point along its
  // edge out of the core helped less (19 420 triangles, 1 518 uncovered).
  const bool defer_on = in_.any_acute;
  // Bisection across a strip of needles (§4.2.3, issue 3). A needle that
  // spans a curved region — its long edges are chords across it, its short
  // edge runs along it — cannot be bisected alone: the projected midpoint of
  // one long edge lies off the chord by the sagitta, so the new triangle
  // between that midpoint and the needle's other long edge lies across the
  // surface (measured on the assembled Delft LoD1.2 domain's rounded step at
  // (49.7, −57.75, 4.8): a fan of 0.4 m needles from one vertex of the flat
  // wall to a column of vertices 5 mm apart on the 3 cm facets; every
  // bisection of a fan edge would have made a triangle 60–85° off the wall,
  // bisection_keeps_surface refused each one, and the region stagnated with
  // 112 uncovered triangles while the column kept being refined). Cutting
  // the strip across, i.e. bisecting the long edges of all its needles in one
  // step, keeps every new triangle along the surface. So when a bisection is
  // refused, the chain of edges is followed through each adjacent triangle
  // whose own single split would be unfaithful, into that triangle's longer
  // other edge, until a triangle takes the single split faithfully; the
  // final triangles are checked against the same limit (the patch's split
  // limit, or the replaced triangle's own faithfulness when that was worse)
  // before anything is changed, and the edges are bisected in chain order
  // (so the diagonals are those that were checked).
  struct ChainEdge {
    std::uint32_t u, v;
    Vec3 p;
    std::uint32_t f;
  };
  // A corner of a checked triangle: an existing vertex, or chain edge k's point (kNone - 1 - k).
  auto corner_pos = [&](std::uint32_t x, const std::vector<ChainEdge>& ce) -> const Vec3& {
    return x < mesh_.pos.size() ? mesh_.pos[x] : ce[kNone - 1 - x].p;
  };
  auto piece_cos = [&](const std::array<std::uint32_t, 3>& t, const std::vector<ChainEdge>& ce,
                       std::uint32_t region) {
    auto corner = [&](std::uint32_t x) {
      return x < mesh_.pos.size() ? std::make_pair(x, kNone)
                                  : std::make_pair(kNone, ce[kNone - 1 - x].f);
    };
    return surface_cos(corner_pos(t[0], ce), corner_pos(t[1], ce), corner_pos(t[2], ce),
                       {corner(t[0]), corner(t[1]), corner(t[2])}, region);
  };
  // The two children of oriented triangle t when its edge from corner e is split at point x.
  auto children = [](const std::array<std::uint32_t, 3>& t, int e, std::uint32_t x) {
    const std::uint32_t a = t[e], b = t[(e + 1) % 3], c = t[(e + 2) % 3];
    return std::array<std::array<std::uint32_t, 3>, 2>{{{a, x, c}, {x, b, c}}};
  };
  constexpr int kMaxChain = 64;
  auto bisect_across = [&](std::uint32_t h0, const Vec3& p0, std::uint32_t f0) -> std::size_t {
    const std::uint32_t region = mesh_.tri_region[h0 / 3];
    const double split_limit = split_cos_limit(mesh_.tri_patch[h0 / 3]);
    std::vector<ChainEdge> ce = {{mesh_.vertex(h0), mesh_.vertex_to(h0), p0, f0}};
    std::vector<std::uint32_t> visited;
    for (const std::uint32_t start : {h0, mesh_.adj[h0]}) {
      std::uint32_t h = start, k_in = 0;
      for (int len = 0;; ++len) {
        const std::uint32_t T = h / 3;
        if (std::find(visited.begin(), visited.end(), T) != visited.end()) return 0;
        visited.push_back(T);
        const auto& tr = mesh_.tris[T];
        const double limit = std::min(split_limit, surface_cos(tr[0], tr[1], tr[2], region));
        const int e = static_cast<int>(h % 3);
        const auto two = children(tr, e, kNone - 1 - k_in);
        if (piece_cos(two[0], ce, region) >= limit && piece_cos(two[1], ce, region) >= limit)
          break;  // this side ends with a single split
        if (len >= kMaxChain) return 0;
        const std::uint32_t e1 = T * 3 + (e + 1) % 3, e2 = T * 3 + (e + 2) % 3;
        auto len2 = [&](std::uint32_t g) {
          return squared_distance(mesh_.pos[mesh_.vertex(g)], mesh_.pos[mesh_.vertex_to(g)]);
        };
        const std::uint32_t out = len2(e1) >= len2(e2) ? e1 : e2;
        if (mesh_.prot[out]) return 0;
        const std::uint32_t u = mesh_.vertex(out), v = mesh_.vertex_to(out);
        if (distance(mesh_.pos[u], mesh_.pos[v]) < min_edge) return 0;
        const Vec3 mid = (mesh_.pos[u] + mesh_.pos[v]) * 0.5;
        std::uint32_t f = kNone;
        const Vec3 p = project_to_region(mid, region, &f);
        if (encroached(mid, u, v) != kNone || encroached(p, u, v) != kNone) return 0;
        if (nearest_old(p) < 0.25 * distance(mid, mesh_.pos[u])) return 0;
        if (defer_on && in_acute_core(p)) return 0;
        ce.push_back({u, v, p, f});
        const auto k_out = static_cast<std::uint32_t>(ce.size() - 1);
        // Both splits of T, in chain order: the child that holds the out edge splits again.
        const int child = out == e1 ? 1 : 0;
        const auto& c = two[child];
        int ce_idx = 0;
        for (int i = 0; i < 3; ++i)
          if ((c[i] == u && c[(i + 1) % 3] == v) || (c[i] == v && c[(i + 1) % 3] == u)) ce_idx = i;
        const auto more = children(c, ce_idx, kNone - 1 - k_out);
        if (piece_cos(two[1 - child], ce, region) < limit ||
            piece_cos(more[0], ce, region) < limit || piece_cos(more[1], ce, region) < limit)
          return 0;
        h = mesh_.adj[out];
        k_in = k_out;
      }
    }
    if (ce.size() < 2) return 0;
    for (const ChainEdge& c : ce) {
      const std::uint32_t h = mesh_.find_halfedge(c.u, c.v);
      if (h == kNone) return 0;  // cannot happen: splits keep the other edges
      const std::uint32_t m = mesh_.add_vertex(c.p, Mesh::face_vertex, region, 0.0, {region});
      mesh_.on_tri[m] = c.f;
      mesh_.split_edge(h, m);
    }
    return ce.size();
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> deferred;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      if (splits > 0 || deferred.empty()) break;
      todo = deferred;
    }
    for (std::size_t k = 0; k < todo.size(); ++k) {
      const auto [u, v] = todo[k];
      const std::uint32_t h = mesh_.find_halfedge(u, v);
      if (h == kNone) continue;
      const std::uint32_t a = mesh_.vertex(h), b = mesh_.vertex_to(h);
      Vec3 face_point;
      std::uint32_t face_tri = kNone;
      if (!mesh_.prot[h]) {
        // On a planar region the midpoint already lies on the PLC; on a curved
        // one this is the projection onto the same smooth region (§4.2.4). The
        // projection can land next to the region's boundary, so the encroachment
        // test looks at both.
        const Vec3 mid = (mesh_.pos[a] + mesh_.pos[b]) * 0.5;
        face_point = project_to_region(mid, mesh_.tri_region[h / 3], &face_tri);
        std::uint32_t pe = encroached(mid, a, b);
        if (pe == kNone) pe = encroached(face_point, a, b);
        if (pe != kNone) {
          add(pe);
          continue;
        }
        // On a faceted curved region the projected midpoint can land on (or
        // next to) a vertex the edge does not connect to (measured on
        // joint.off's faceted cylinder: exact duplicates, zero C4 radii, a
        // cascade to the radius floor). Such an edge is left for the power
        // flips and the neighbours' splits.
        if (nearest_old(face_point) < 0.25 * distance(mid, mesh_.pos[a])) continue;
        if (pass == 0 && defer_on && in_acute_core(face_point)) {
          deferred.push_back({u, v});
          continue;
        }
        if (!bisection_keeps_surface(h, face_point, face_tri)) {
          splits += bisect_across(h, face_point, face_tri);
          continue;
        }
      }
      std::uint32_t m;
      if (mesh_.prot[h]) {
        // A vertex on a protected edge stays on its input edge: parameterise it.
        std::uint32_t e = kNone;
        if (mesh_.kind[a] == Mesh::edge_vertex)
          e = mesh_.host[a];
        else if (mesh_.kind[b] == Mesh::edge_vertex)
          e = mesh_.host[b];
        else
          e = in_.edge_index.at(edge_key(a, b));
        const auto [ea, eb] = in_.edges[e];
        auto param_of = [&](std::uint32_t x) {
          if (mesh_.kind[x] == Mesh::edge_vertex) return mesh_.param[x];
          return x == ea ? 0.0 : 1.0;
        };
        const double ta = param_of(a), tb = param_of(b);
        double t = 0.5 * (ta + tb);
        const double len = distance(mesh_.pos[a], mesh_.pos[b]);
        // Vertices made earlier in this pass (encroachment splits) have no sphere yet.
        const bool sized = a < radius_.size() && b < radius_.size();
        const double ra = sized ? radius_[a] : 0.0, rb = sized ? radius_[b] : 0.0;
        if (sized && ra + rb < len && len > 0) {
          // Midpoint of the part of the edge the two spheres leave open (Fig. 4.2b).
          double f = 0.5 * (ra + (len - rb)) / len;
          f = std::clamp(f, 0.25, 0.75);
          t = ta + (tb - ta) * f;
        }
        const Vec3 p = in_.points[ea] + (in_.points[eb] - in_.points[ea]) * t;
        std::vector<std::uint32_t> regs = {in_.region[in_.edge_faces[e][0]],
                                           in_.region[in_.edge_faces[e][1]]};
        std::sort(regs.begin(), regs.end());
        regs.erase(std::unique(regs.begin(), regs.end()), regs.end());
        m = mesh_.add_vertex(p, Mesh::edge_vertex, e, t, regs);
        ++split_protected;
      } else {
        const std::uint32_t region = mesh_.tri_region[h / 3];
        m = mesh_.add_vertex(face_point, Mesh::face_vertex, region, 0.0, {region});
        mesh_.on_tri[m] = face_tri;
      }
      mesh_.split_edge(h, m);
      ++splits;
    }
  }
  return splits;
}

void RefinerState::publish(const IterationReport& rep, const std::vector<std::uint8_t>& bad) {
  auto snap = std::make_shared<RefinementSnapshot>();
  snap->report = rep;
  snap->converged = rep.converged;
  RefinedSurface& s = snap->surface;
  s.vertices = mesh_.pos;
  s.triangles = mesh_.tris;
  s.triangle_patch = mesh_.tri_patch;
  s.patch_names = patch_names_;
  s.radius = radius_;
  s.origin = origin_;
  snap->condition = condition_;
  for (std::uint32_t h = 0; h < mesh_.adj.size(); ++h)
    if (mesh_.prot[h] && h < mesh_.adj[h])
      snap->protected_edges.push_back({mesh_.vertex(h), mesh_.vertex_to(h)});
  for (std::uint32_t v = 0; v < in_.corner.size(); ++v)
    if (in_.corner[v]) snap->protected_vertices.push_back(v);
  for (std::uint32_t t = 0; t < mesh_.tris.size(); ++t) {
    if (bad[t])
      snap->uncovered_triangles.push_back(t);
    else
      snap->seed_pairs.push_back(seeds_[t]);
  }
  // Non-converging regions: connected uncovered triangles.
  if (!rep.converged) {
    std::vector<std::uint8_t> done(mesh_.tris.size(), 0);
    for (std::uint32_t t0 : snap->uncovered_triangles) {
      if (done[t0]) continue;
      NonConvergingRegion reg;
      reg.patch = mesh_.tri_patch[t0];
      std::vector<std::uint32_t> stack = {t0};
      done[t0] = 1;
      double area = 0;
      Vec3 c;
      std::array<std::size_t, 7> votes{};
      while (!stack.empty()) {
        const std::uint32_t t = stack.back();
        stack.pop_back();
        ++reg.triangles;
        const auto& tr = mesh_.tris[t];
        const double a = triangle_area(mesh_.pos[tr[0]], mesh_.pos[tr[1]], mesh_.pos[tr[2]]);
        area += a;
        c += (mesh_.pos[tr[0]] + mesh_.pos[tr[1]] + mesh_.pos[tr[2]]) * (a / 3.0);
        for (std::uint32_t v : tr) ++votes[static_cast<int>(condition_[v])];
        for (int e = 0; e < 3; ++e) {
          const std::uint32_t n = mesh_.adj[t * 3 + e] / 3;
          if (bad[n] && !done[n]) {
            done[n] = 1;
            stack.push_back(n);
          }
        }
      }
      reg.center = area > 0 ? c / area : mesh_.pos[mesh_.tris[t0][0]];
      reg.condition = static_cast<LimitingCondition>(std::max_element(votes.begin(), votes.end()) -
                                                     votes.begin());
      snap->non_converging.push_back(reg);
    }
  }
  set_snapshot(std::move(snap));
}

IterationReport RefinerState::step() {
  if (finished) return history.empty() ? IterationReport{} : history.back();
  const auto t_start = Clock::now();
  IterationReport rep;
  rep.iteration = ++iteration_;

  smooth_surface(rep);
  auto t0 = Clock::now();
  compute_radii();
  rep.seconds_radii = seconds_since(t0);

  t0 = Clock::now();
  rep.flips = flip_to_regular();
  rep.seconds_flips = seconds_since(t0);

  t0 = Clock::now();
  std::vector<CoverEvent> events;
  std::vector<std::uint8_t> shrunk(mesh_.pos.size(), 0);
  evaluate_seeds(nullptr, events);
  while (!events.empty() && rep.shrink_rounds < config_.limits.max_shrink_iterations) {
    const std::vector<std::uint32_t> changed = shrink(events, shrunk, rep.shrunk_spheres);
    ++rep.shrink_rounds;
    if (changed.empty()) break;
    // Shrinking only lowers radii, so the only seeds that can become covered
    // are those that moved: the seeds of triangles at a shrunk sphere.
    // The triangles of this round's events are re-evaluated too (shrinking
    // their covering sphere resolved them without moving their seeds).
    std::vector<std::uint32_t> touched;
    for (const CoverEvent& ev : events) touched.push_back(ev.triangle);
    for (std::uint32_t v : changed) {
      const std::uint32_t t0 = mesh_.vtri[v];
      std::uint32_t t = t0;
      for (int guard = 0; guard < 100000; ++guard) {
        touched.push_back(t);
        const auto& tr = mesh_.tris[t];
        const int i = tr[0] == v ? 0 : (tr[1] == v ? 1 : 2);
        t = mesh_.adj[t * 3 + (i + 2) % 3] / 3;
        if (t == t0) break;
      }
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    evaluate_seeds(&touched, events);
  }
  rep.seconds_shrink = seconds_since(t0);

  // Evaluation (the state the snapshot shows).
  const std::size_t nt = mesh_.tris.size();
  std::vector<std::uint8_t> bad(nt, 0);
  std::vector<std::uint32_t> to_split;
  for (const CoverEvent& ev : events) bad[ev.triangle] = 1;
  rep.covered_seeds = events.size();
  for (std::uint32_t t = 0; t < nt; ++t) {
    const auto& tr = mesh_.tris[t];
    const bool oversized = triangle_area(mesh_.pos[tr[0]], mesh_.pos[tr[1]], mesh_.pos[tr[2]]) >
                           max_area(mesh_.tri_patch[t]);
    if (!seed_valid_[t]) {
      ++rep.uncovered_triangles;
      bad[t] = 1;
    }
    if (oversized) ++rep.oversized_triangles;
    if (bad[t] || oversized) to_split.push_back(t);
  }
  std::vector<std::uint32_t> open_edges;
  for (std::uint32_t h = 0; h < mesh_.adj.size(); ++h)
    if (mesh_.prot[h] && h < mesh_.adj[h]) {
      const std::uint32_t a = mesh_.vertex(h), b = mesh_.vertex_to(h);
      if (radius_[a] + radius_[b] <= distance(mesh_.pos[a], mesh_.pos[b])) open_edges.push_back(h);
    }
  rep.open_protected_edges = open_edges.size();
  rep.vertices = mesh_.pos.size();
  rep.triangles = nt;
  {
    std::vector<double> r;
    r.reserve(radius_.size());
    for (double x : radius_)
      if (x > 0) r.push_back(x);
    if (!r.empty()) {
      rep.min_radius = *std::min_element(r.begin(), r.end());
      std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
      rep.median_radius = r[r.size() / 2];
    }
  }
  rep.converged = to_split.empty() && open_edges.empty();
  converged_ = rep.converged;
  rep.seconds = seconds_since(t_start);
  publish(rep, bad);

  if (rep.converged) {
    finished = true;
    stop_reason = "converged";
  } else {
    t0 = Clock::now();
    std::size_t split_protected = 0;
    const std::size_t splits = split(to_split, open_edges, split_protected);
    rep.split_edges = split_protected;
    rep.split_triangles = splits - split_protected;
    rep.seconds_split = seconds_since(t0);
    const std::size_t failing =
        rep.uncovered_triangles + rep.covered_seeds + rep.open_protected_edges;
    if (failing < best_bad_ || rep.oversized_triangles > 0) {
      best_bad_ = std::min(best_bad_, failing);
      since_best_ = 0;
    } else {
      ++since_best_;
    }
    if (mesh_.tris.size() >= config_.limits.max_triangles) {
      finished = true;
      stop_reason = "triangle limit";
    } else if (splits == 0) {
      finished = true;
      stop_reason = "stagnation (nothing left to split above the radius floor)";
    } else if (since_best_ >=
               std::max(1, smoothing_active()
                               ? std::min(config_.limits.stagnation_iterations, kSmoothingPatience)
                               : config_.limits.stagnation_iterations)) {
      finished = true;
      stop_reason = "stagnation";
    } else if (iteration_ - iteration_base_ >= config_.limits.max_iterations) {
      finished = true;
      stop_reason = "iteration limit";
    }
    if (finished) rep.restarted_without_smoothing = retry_without_smoothing();
  }
  rep.seconds = seconds_since(t_start);
  // The snapshot keeps the evaluated state; its report gets the split counts too.
  auto snap = std::make_shared<RefinementSnapshot>(*get_snapshot());
  snap->report = rep;
  set_snapshot(std::move(snap));
  history.push_back(rep);
  return rep;
}

IterationReport RefinerState::cancellable_step(const std::atomic<bool>* cancel, bool keep_state) {
  if (!cancel || finished) return step();
  if (!keep_state) {
    // No copy of the mesh (the CLI's peak memory stays as it was): the
    // interrupted iteration leaves a half-done mesh, so no step may follow.
    cancel_ = cancel;
    try {
      IterationReport rep = step();
      cancel_ = nullptr;
      return rep;
    } catch (const Cancelled&) {
      cancel_ = nullptr;
      finished = true;
      stop_reason = "cancelled";
      throw;
    }
  }
  // Everything that survives from one iteration to the next (radii, seeds
  // and the point tree are recomputed from the mesh at the start of each
  // step). A copy per step costs O(vertices), small against the step itself.
  struct Checkpoint {
    Mesh mesh;
    int iteration;
    std::size_t best_bad;
    int since_best;
    bool converged;
    std::size_t history;
    std::shared_ptr<const RefinementSnapshot> snapshot;
  } saved{mesh_, iteration_, best_bad_, since_best_, converged_, history.size(), get_snapshot()};
  cancel_ = cancel;
  try {
    IterationReport rep = step();
    cancel_ = nullptr;
    return rep;
  } catch (...) {
    cancel_ = nullptr;
    mesh_ = std::move(saved.mesh);
    iteration_ = saved.iteration;
    best_bad_ = saved.best_bad;
    since_best_ = saved.since_best;
    converged_ = saved.converged;
    history.resize(saved.history);
    finished = false;
    stop_reason.clear();
    set_snapshot(std::move(saved.snapshot));
    throw;
  }
}

}  // namespace refine

double Refiner::automatic_max_triangle_area(const Domain& domain) {
  BoundingBox box = domain.bbox;
  if (box.empty())
    for (const Vec3& p : domain.surface.points) box.add(p);
  const double h = box.diagonal() / 25.0;
  return std::sqrt(3.0) / 4.0 * h * h;
}

Refiner::Refiner(const Domain& domain, const CaseConfig& config)
    : state_(std::make_unique<refine::RefinerState>(domain, config)) {}
Refiner::~Refiner() = default;

IterationReport Refiner::step(const std::atomic<bool>* cancel) {
  return state_->cancellable_step(cancel);
}

void Refiner::run(int max_iterations, const std::atomic<bool>* cancel,
                  const std::function<void(const IterationReport&)>& progress) {
  int done = 0;
  while (!state_->finished && (max_iterations < 0 || done < max_iterations)) {
    if (cancel && cancel->load()) {
      state_->finished = true;
      state_->stop_reason = "cancelled";
      throw Cancelled();
    }
    const IterationReport rep = state_->cancellable_step(cancel, /*keep_state=*/false);
    ++done;
    if (progress) progress(rep);
  }
}

std::shared_ptr<const RefinementSnapshot> Refiner::snapshot() const {
  return state_->get_snapshot();
}
bool Refiner::converged() const {
  const auto s = state_->get_snapshot();
  return s && s->converged;
}
Refiner::InputFeatures Refiner::input_features() const {
  return state_->input_features();
}
bool Refiner::finished() const {
  return state_->finished;
}
std::string Refiner::stop_reason() const {
  return state_->stop_reason;
}
const std::vector<IterationReport>& Refiner::history() const {
  return state_->history;
}

RefinedSurface Refiner::refined_surface() const {
  const auto s = state_->get_snapshot();
  return s ? s->surface : RefinedSurface{};
}
std::vector<SeedPair> Refiner::seed_pairs() const {
  const auto s = state_->get_snapshot();
  return s ? s->seed_pairs : std::vector<SeedPair>{};
}

}  // namespace urbanvoro
