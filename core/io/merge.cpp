// Vertex merging and the local origin (issue 2: City4CFD's output_separately
// files share boundary vertices only by coordinate; national-grid coordinates
// need a local origin).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/io/read.h"
#include "core/io/text_scan.h"

namespace urbanvoro {

namespace {

void renumber(TriangleSoup& soup, const std::vector<std::uint32_t>& rep) {
  // `rep[i]` <= i is the representative of vertex i; keep representatives
  // in their original order.
  const std::size_t n = soup.points.size();
  std::vector<std::uint32_t> new_index(n);
  std::uint32_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (rep[i] == i) {
      new_index[i] = count;
      soup.points[count] = soup.points[i];
      ++count;
    } else {
      new_index[i] = new_index[rep[i]];
    }
  }
  soup.points.resize(count);
  for (Triangle& t : soup.triangles)
    for (std::uint32_t& v : t) v = new_index[v];
}

void merge_exact(TriangleSoup& soup) {
  const std::size_t n = soup.points.size();
  if (n < 2) return;
  // Sorting beats hashing here and is deterministic; `<` treats -0 == +0.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  const std::vector<Vec3>& p = soup.points;
  auto less = [&](std::uint32_t a, std::uint32_t b) {
    const Vec3 &u = p[a], &v = p[b];
    if (u.x != v.x) return u.x < v.x;
    if (u.y != v.y) return u.y < v.y;
    if (u.z != v.z) return u.z < v.z;
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> rep(n);
  bool any = false;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && p[order[j]] == p[order[i]]) ++j;
    for (std::size_t k = i; k < j; ++k) rep[order[k]] = order[i];  // smallest index first
    any |= j - i > 1;
    i = j;
  }
  if (any) renumber(soup, rep);
}

/// Open-addressing hash grid: cell -> first representative in it, further
/// ones chained through `next`. No allocation per cell or per point.
class HashGrid {
 public:
  using Cell = std::array<std::int64_t, 3>;
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  explicit HashGrid(std::size_t points) : next_(points, kNone) {
    std::size_t cap = 16;
    while (cap < 2 * points) cap *= 2;
    slots_.assign(cap, Slot{{0, 0, 0}, kNone});
    mask_ = cap - 1;
  }
  std::uint32_t head(const Cell& c) const {
    for (std::size_t i = hash(c) & mask_;; i = (i + 1) & mask_) {
      if (slots_[i].head == kNone) return kNone;
      if (slots_[i].cell == c) return slots_[i].head;
    }
  }
  std::uint32_t next(std::uint32_t v) const { return next_[v]; }
  void insert(const Cell& c, std::uint32_t v) {
    for (std::size_t i = hash(c) & mask_;; i = (i + 1) & mask_) {
      if (slots_[i].head == kNone) {
        slots_[i] = Slot{c, v};
        return;
      }
      if (slots_[i].cell == c) {
        next_[v] = slots_[i].head;
        slots_[i].head = v;
        return;
      }
    }
  }

 private:
  struct Slot {
    Cell cell;
    std::uint32_t head;
  };
  static std::size_t hash(const Cell& c) {
    std::uint64_t h = static_cast<std::uint64_t>(c[0]) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(c[1]) * 0xC2B2AE3D27D4EB4Full;
    h ^= static_cast<std::uint64_t>(c[2]) * 0x165667B19E3779F9ull;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> next_;
  std::size_t mask_ = 0;
};

}  // namespace

void merge_vertices(TriangleSoup& soup, double tolerance) {
  if (!(tolerance > 0)) return merge_exact(soup);
  BoundingBox box;
  for (const Vec3& q : soup.points) box.add(q);
  const double reach = std::max({std::fabs(box.min.x), std::fabs(box.min.y), std::fabs(box.min.z),
                                 std::fabs(box.max.x), std::fabs(box.max.y), std::fabs(box.max.z)});
  // Cell indices must fit an int64; a tolerance that small is below double
  // resolution at these coordinates anyway.
  if (!(reach / tolerance < 1e15)) return merge_exact(soup);
  // Cells of twice the tolerance: a ball of radius `tolerance` meets at most
  // two cells per axis (its own and the nearer neighbour), 8 in all.
  const double cell = 2 * tolerance, inv = 1.0 / cell, tol2 = tolerance * tolerance;
  const std::size_t n = soup.points.size();
  HashGrid grid(n);
  std::vector<std::uint32_t> rep(n);
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& q = soup.points[i];
    HashGrid::Cell c, side;
    for (int d = 0; d < 3; ++d) {
      const double f = q[d] * inv, fl = std::floor(f);
      c[d] = static_cast<std::int64_t>(fl);
      side[d] = f - fl < 0.5 ? -1 : 1;
    }
    std::uint32_t found = static_cast<std::uint32_t>(i);
    double best = tol2;
    for (int m = 0; m < 8; ++m) {
      const HashGrid::Cell k{c[0] + ((m & 1) ? side[0] : 0), c[1] + ((m & 2) ? side[1] : 0),
                             c[2] + ((m & 4) ? side[2] : 0)};
      for (std::uint32_t r = grid.head(k); r != HashGrid::kNone; r = grid.next(r)) {
        const double d = squared_distance(q, soup.points[r]);
        // The nearest earlier representative; ties to the lowest index.
        if (d <= best && (found == i || d < best || r < found)) {
          best = d;
          found = r;
        }
      }
    }
    rep[i] = found;
    if (found == i)
      grid.insert(c, static_cast<std::uint32_t>(i));
    else
      any = true;
  }
  if (any) renumber(soup, rep);
}

namespace {
double axis_origin(double lo, double hi) {
  // Only boxes far from 0 compared with their size need moving (national
  // grids). x - o is exact when 0 <= o <= 2x (same sign, |x - o| <= |x|) and
  // o is an integer while ulp(x) <= 1 (|x| < 2^52); centre > extent implies
  // 2·lo > centre, so the clamp only matters for rounding at the edge.
  constexpr double kMax = 4503599627370496.0;  // 2^52
  if (!(lo <= hi) || std::fabs(lo) >= kMax || std::fabs(hi) >= kMax) return 0.0;
  const double centre = 0.5 * (lo + hi), extent = hi - lo;
  if (lo > 0 && centre > extent) return std::min(std::round(centre), std::floor(2 * lo));
  if (hi < 0 && -centre > extent) return std::max(std::round(centre), std::ceil(2 * hi));
  return 0.0;
}
}  // namespace

void translate_to_local_origin(TriangleSoup& soup) {
  BoundingBox box;
  for (const Vec3& q : soup.points) box.add(q);
  if (box.empty()) return;
  const Vec3 o{axis_origin(box.min.x, box.max.x), axis_origin(box.min.y, box.max.y),
               axis_origin(box.min.z, box.max.z)};
  if (o == Vec3{0, 0, 0}) return;
  for (Vec3& q : soup.points) q -= o;
  soup.origin += o;
}

namespace io_detail {
std::string file_stem(const std::string& filename) {
  std::string name = std::filesystem::path(filename).filename().string();
  auto lower_ends = [&](const char* ext) {
    const std::size_t n = std::strlen(ext);
    if (name.size() <= n) return false;
    for (std::size_t i = 0; i < n; ++i)
      if (std::tolower(static_cast<unsigned char>(name[name.size() - n + i])) != ext[i])
        return false;
    return true;
  };
  if (lower_ends(".gz")) name.resize(name.size() - 3);
  for (const char* ext : {".obj", ".stl", ".off"})
    if (lower_ends(ext)) {
      name.resize(name.size() - 4);
      break;
    }
  return name.empty() ? std::string("surface") : name;
}
}  // namespace io_detail

}  // namespace urbanvoro
