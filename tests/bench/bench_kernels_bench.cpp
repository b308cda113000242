// The hot kernels at several sizes (issue 7), so the growth of cost with
// input size is measured, not assumed: sphere radii (C1–C4, thesis §4.2.1),
// shrinking (§4.2.2), one whole refinement iteration, triplet intersection
// (appendix A), Delaunay + dual (§5.1.3) and polyMesh writing.
//
//   build/bench/bench_kernels_bench --benchmark_format=json > kernels.json
//   tests/bench/compare/fit_exponents.py kernels.json
//
// Each benchmark sets the counter "n" (triangles or cells); the fit script
// regresses log(time) on log(n). Google Benchmark's own BigO fit
// (->Complexity) is printed too, but it only picks among fixed classes.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <random>

#include "../unit/refine_fixtures.h"
#include "core/export/polymesh_writer.h"
#include "core/seeds/surface_seeds.h"
#include "core/voronoi/build_voronoi.h"

using namespace urbanvoro;
using namespace urbanvoro::testing;

namespace {

// A unit box with each face split into k×k squares: 12 k² triangles. One
// thread, so the figures are the kernel's, not the scheduler's.
const Domain& box(int k) {
  static std::map<int, Domain> cache;
  auto it = cache.find(k);
  if (it == cache.end()) it = cache.emplace(k, box_domain({0, 0, 0}, {1, 1, 1}, k, false)).first;
  return it->second;
}

CaseConfig one_thread() {
  CaseConfig cfg;
  cfg.threads = 1;
  return cfg;
}

// Refinement iteration 1 of the box; the report times its phases, so one
// run gives the radius, shrink and whole-iteration figures.
template <double IterationReport::*Phase>
void BM_RefinePhase(benchmark::State& state) {
  const Domain& d = box(static_cast<int>(state.range(0)));
  IterationReport rep;
  for (auto _ : state) {
    Refiner r(d, one_thread());
    rep = r.step();
    state.SetIterationTime(rep.*Phase);
  }
  state.counters["n"] = static_cast<double>(d.surface.triangles.size());
  state.counters["shrunk"] = static_cast<double>(rep.shrunk_spheres);
  state.SetComplexityN(static_cast<int64_t>(d.surface.triangles.size()));
}
void BM_SphereRadii(benchmark::State& s) {
  BM_RefinePhase<&IterationReport::seconds_radii>(s);
}
void BM_Shrinking(benchmark::State& s) {
  BM_RefinePhase<&IterationReport::seconds_shrink>(s);
}
void BM_RefineIteration(benchmark::State& s) {
  BM_RefinePhase<&IterationReport::seconds>(s);
}

#define URBANVORO_REFINE_SIZES ->Arg(12)->Arg(24)->Arg(48)->Arg(72)
BENCHMARK(BM_SphereRadii)
URBANVORO_REFINE_SIZES->UseManualTime()
    ->Iterations(1)
    ->Repetitions(2)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();
BENCHMARK(BM_Shrinking)
URBANVORO_REFINE_SIZES->UseManualTime()
    ->Iterations(1)
    ->Repetitions(2)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();
BENCHMARK(BM_RefineIteration)
URBANVORO_REFINE_SIZES->UseManualTime()
    ->Iterations(1)
    ->Repetitions(2)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

// Seed pairs of every triangle of the refined surface after one iteration.
void BM_TripletIntersection(benchmark::State& state) {
  Refiner r(box(static_cast<int>(state.range(0))), one_thread());
  r.step();
  const RefinedSurface s = r.refined_surface();
  for (auto _ : state) {
    std::vector<SeedPair> pairs = compute_seed_pairs(s);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["n"] = static_cast<double>(s.triangles.size());
  state.SetComplexityN(static_cast<int64_t>(s.triangles.size()));
}
BENCHMARK(BM_TripletIntersection)
URBANVORO_REFINE_SIZES->Unit(benchmark::kMillisecond)->Complexity();

// Random sites in the unit cube, cells in [0.05, 0.95]^3 (as voronoi_bench).
DualSites random_sites(std::size_t cells) {
  const auto n = static_cast<std::size_t>(double(cells) / 0.729);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  DualSites s;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    s.points.push_back(p);
    s.inside.push_back(p.x > 0.05 && p.x < 0.95 && p.y > 0.05 && p.y < 0.95 && p.z > 0.05 &&
                       p.z < 0.95);
    s.triangle.push_back(-1);
    s.patch.push_back(0);
  }
  return s;
}

void BM_DelaunayAndDual(benchmark::State& state) {
  const DualSites s = random_sites(static_cast<std::size_t>(state.range(0)));
  std::size_t cells = 0;
  for (auto _ : state) {
    PolyMesh m = build_voronoi_dual(s, {"boundary"}, nullptr);
    cells = m.cell_count;
    benchmark::DoNotOptimize(m.points.data());
  }
  state.counters["n"] = static_cast<double>(cells);
  state.SetComplexityN(static_cast<int64_t>(cells));
}
BENCHMARK(BM_DelaunayAndDual)
    ->Arg(10000)
    ->Arg(30000)
    ->Arg(100000)
    ->Arg(300000)
    ->Iterations(1)
    ->Repetitions(2)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Complexity();

void BM_PolyMeshWrite(benchmark::State& state) {
  const PolyMesh m = build_voronoi_dual(random_sites(static_cast<std::size_t>(state.range(0))),
                                        {"boundary"}, nullptr);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("bench_kernels_polymesh_" + std::to_string(::getpid()));
  for (auto _ : state) {
    write_polymesh(m, dir, FoamFormat::ascii);
  }
  std::filesystem::remove_all(dir);
  state.counters["n"] = static_cast<double>(m.cell_count);
  state.SetComplexityN(static_cast<int64_t>(m.cell_count));
}
BENCHMARK(BM_PolyMeshWrite)
    ->Arg(10000)
    ->Arg(30000)
    ->Arg(100000)
    ->Iterations(1)
    ->Repetitions(2)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Complexity();

}  // namespace

BENCHMARK_MAIN();
