// Cost of a Voronoi cross-section (core/voronoi/slice.h): the GUI recomputes
// the slice on the UI thread while the plane is dragged, so this says up to
// which mesh size dragging stays interactive (one slice per frame): the full
// scan (slice_mesh) against the face hierarchy the GUI uses (SliceIndex).
//   build/bench/gui_slice_bench
#include <benchmark/benchmark.h>

#include <chrono>
#include <map>
#include <memory>

#include "core/voronoi/build_voronoi.h"
#include "core/voronoi/slice.h"
#include "tests/unit/voronoi_fixtures.h"

namespace urbanvoro {
namespace {

// The Voronoi mesh of a jittered n^3 lattice of inside sites in a ring of
// outside ones (convex cells of ~14 faces, like the interior of a real mesh).
const PolyMesh& lattice_mesh(int n) {
  static std::map<int, std::unique_ptr<PolyMesh>> cache;
  auto& m = cache[n];
  if (!m) {
    const DualSites sites = test::lattice_sites(-1, n, 0, n - 1, 1.0, 0.3, 3);
    VoronoiOptions options;
    options.threads = 0;
    m = std::make_unique<PolyMesh>(build_voronoi_dual(sites, {"outside"}, nullptr, options));
  }
  return *m;
}

void BM_SliceVoronoiMesh(benchmark::State& bs) {
  const int n = static_cast<int>(bs.range(0));
  const PolyMesh& m = lattice_mesh(n);
  const SlicePlane plane{normalized(Vec3{0.2, 0.3, 1.0}), 0.5 * n};
  std::size_t polygons = 0;
  for (auto _ : bs) {
    const MeshSlice s = slice_mesh(m, plane);
    polygons = s.size();
    benchmark::DoNotOptimize(s.points.data());
  }
  bs.counters["cells"] = static_cast<double>(m.cell_count);
  bs.counters["polygons"] = static_cast<double>(polygons);
}
BENCHMARK(BM_SliceVoronoiMesh)->Arg(20)->Arg(40)->Arg(60)->Arg(100)->Unit(benchmark::kMillisecond);

// The same slices through SliceIndex (what the GUI uses): built once per
// mesh, off the UI thread; each slice visits only faces whose box the plane crosses.
void BM_SliceWithIndex(benchmark::State& bs) {
  const int n = static_cast<int>(bs.range(0));
  const PolyMesh& m = lattice_mesh(n);
  const auto t0 = std::chrono::steady_clock::now();
  const SliceIndex index(m);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const SlicePlane plane{normalized(Vec3{0.2, 0.3, 1.0}), 0.5 * n};
  std::size_t polygons = 0;
  for (auto _ : bs) {
    const MeshSlice s = index.slice(plane);
    polygons = s.size();
    benchmark::DoNotOptimize(s.points.data());
  }
  bs.counters["cells"] = static_cast<double>(m.cell_count);
  bs.counters["polygons"] = static_cast<double>(polygons);
  bs.counters["faces_visited"] = static_cast<double>(index.last_candidates());
  bs.counters["faces"] = static_cast<double>(m.face_count());
  bs.counters["index_build_ms"] = 1e3 * build_s;
}
BENCHMARK(BM_SliceWithIndex)->Arg(20)->Arg(40)->Arg(60)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace urbanvoro

BENCHMARK_MAIN();
