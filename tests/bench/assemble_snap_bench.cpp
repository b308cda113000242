// The geometric tolerance of assembly (core/assemble/snap.cpp) on City4CFD's
// Delft LoD1.2 output: seconds per assembly at each tolerance (in mm), and
// what it does to the refinement's first spheres (thesis §3.2.3: one
// iteration's radii at the input vertices, the per-vertex limiting
// condition of the refiner's snapshot). Run:
//   build/bench/assemble_snap_bench --benchmark_filter='LoD12/100'
// Counters: vertices_merged, onto_edges, kept_in_place, max_displacement,
// volume_change, first spheres below 1 / 5 / 10 cm and the smallest one
// (measured 2026-12-13: 0 mm -> 948 below 5 cm, smallest 1.0 mm;
// 100 mm -> 25, smallest 9.8 mm).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>

#include "core/assemble/assemble.h"
#include "core/io/read.h"
#include "core/refine/refiner.h"

namespace {

const std::filesystem::path kData = URBANVORO_DATA_DIR;

void BM_SnapDelftLoD12(benchmark::State& state) {
  const urbanvoro::TriangleSoup soup =
      urbanvoro::read_surface({kData / "real/delft_city4cfd/Delft_lod12.obj"});
  urbanvoro::AssembleOptions options;
  options.snap_tolerance = static_cast<double>(state.range(0)) / 1000.0;
  urbanvoro::AssembleResult r;
  for (auto _ : state) {
    r = urbanvoro::assemble(soup, options);
    benchmark::DoNotOptimize(r.report.triangles_out);
  }
  const urbanvoro::SnapReport& s = r.report.snap;
  state.counters["valid"] = r.valid() ? 1 : 0;
  state.counters["triangles_out"] = static_cast<double>(r.report.triangles_out);
  state.counters["vertices_merged"] = static_cast<double>(s.vertices_merged);
  state.counters["onto_edges"] = static_cast<double>(s.vertices_onto_edges);
  state.counters["kept_in_place"] = static_cast<double>(s.vertices_kept);
  state.counters["max_displacement"] = s.max_displacement;
  state.counters["volume_change"] = s.volume_after - s.volume_before;
  if (!r.valid()) return;
  // First spheres: one refinement iteration with automatic sizing.
  const urbanvoro::Domain& domain = r.validation.domain;
  urbanvoro::CaseConfig config;
  config.threads = 2;
  urbanvoro::Refiner refiner(domain, config);
  refiner.step();
  const auto snap = refiner.snapshot();
  const std::size_t n = std::min(domain.surface.points.size(), snap->surface.radius.size());
  double smallest = 1e300;
  std::size_t below1 = 0, below5 = 0, below10 = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const double radius = snap->surface.radius[v];
    smallest = std::min(smallest, radius);
    below1 += radius < 0.01;
    below5 += radius < 0.05;
    below10 += radius < 0.1;
  }
  state.counters["first_sphere_min"] = smallest;
  state.counters["first_spheres_below_1cm"] = static_cast<double>(below1);
  state.counters["first_spheres_below_5cm"] = static_cast<double>(below5);
  state.counters["first_spheres_below_10cm"] = static_cast<double>(below10);
}
BENCHMARK(BM_SnapDelftLoD12)
    ->Arg(0)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
