// Cost of a Voronoi cross-section (core/voronoi/slice.h) while the plane is
// dragged (one new plane per frame): the full scan (slice_mesh) against the
// face hierarchy the GUI uses (SliceIndex), and what the UI thread itself pays
// per drag event when large meshes are sliced on app/gui/slice_worker.h.
//   build/bench/gui_slice_bench
#include <benchmark/benchmark.h>

#include <chrono>
#include <map>
#include <memory>
#include <thread>

#include "app/gui/slice_worker.h"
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

// A drag as the GUI does it for a large mesh, at 60 frames per second: each
// frame posts the moved plane to the worker and collects the newest finished
// section (Controller::poll). The time (manual) is the UI thread's own per
// frame; `sections_per_frame` says how many of the planes were cut (the rest
// were superseded while one was being cut), `last_section_ms` how long after
// the drag stopped its last section was there. The plane sweeps the middle
// half of the mesh, so every section is a full one.
void BM_SliceDragFrameOnUiThread(benchmark::State& bs) {
  const int n = static_cast<int>(bs.range(0));
  static std::map<int, std::shared_ptr<gui::BuiltMesh>> meshes;
  auto& built = meshes[n];
  if (!built) {
    built = std::make_shared<gui::BuiltMesh>();
    built->mesh = lattice_mesh(n);
    built->slice_index = std::make_unique<SliceIndex>(built->mesh);
  }
  gui::SliceWorker worker;
  std::size_t frames = 0;
  for (auto _ : bs) {
    const double offset = n * (0.25 + 0.5 * static_cast<double>(frames % 120) / 120.0);
    const auto t0 = std::chrono::steady_clock::now();
    worker.request(built, {normalized(Vec3{0.2, 0.3, 1.0}), offset});
    if (auto r = worker.take()) benchmark::DoNotOptimize(r->polygons.points.data());
    bs.SetIterationTime(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ++frames;
    std::this_thread::sleep_for(std::chrono::microseconds(16667));
  }
  const auto t0 = std::chrono::steady_clock::now();
  worker.wait_idle();
  bs.counters["last_section_ms"] =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bs.counters["cells"] = static_cast<double>(built->mesh.cell_count);
  bs.counters["sections_per_frame"] = static_cast<double>(worker.computed()) /
                                      static_cast<double>(std::max<std::size_t>(frames, 1));
}
BENCHMARK(BM_SliceDragFrameOnUiThread)
    ->Arg(60)
    ->Arg(100)
    ->Iterations(240)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace urbanvoro

BENCHMARK_MAIN();
