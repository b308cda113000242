// Refinement speed (issue 3): one iteration on a ~100 000-triangle surface
// and refinement of the largest bundled sample (two_buildings) and of the
// shared mechanical part oblong.off to convergence, each at 1 and 2 TBB
// threads side by side in one run; 5 repetitions, medians reported.
//   cmake -B build -DURBANVORO_BUILD_BENCH=ON && cmake --build build --target refine_bench
//   build/bench/refine_bench
// The same result comes out whatever the thread count (the refiner is
// deterministic, tests/unit/refine_convergence_test.cpp), so the counters
// (iterations, triangles) must agree between the _1t and _2t rows.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "../unit/refine_fixtures.h"

using namespace urbanvoro;
using namespace urbanvoro::testing;

namespace {

// A 1×1×1 box with each face split into 91×91 cells: 6·2·91² = 99 372 triangles.
const Domain& big_box() {
  static const Domain d = box_domain({0, 0, 0}, {1, 1, 1}, 91, false);
  return d;
}

void BM_RefineFirstIteration100k(benchmark::State& state) {
  CaseConfig cfg;
  cfg.threads = static_cast<int>(state.range(0));
  IterationReport rep;
  for (auto _ : state) {
    state.PauseTiming();
    Refiner r(big_box(), cfg);
    state.ResumeTiming();
    rep = r.step();
    benchmark::DoNotOptimize(rep);
  }
  state.counters["triangles"] = static_cast<double>(rep.triangles);
  state.counters["radii_s"] = rep.seconds_radii;
  state.counters["flips_s"] = rep.seconds_flips;
  state.counters["shrink_s"] = rep.seconds_shrink;
  state.counters["split_s"] = rep.seconds_split;
}
BENCHMARK(BM_RefineFirstIteration100k)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RefineToConvergence(benchmark::State& state, const std::string& rel, int threads) {
  const std::filesystem::path p = rel.rfind("assets/", 0) == 0
                                      ? std::filesystem::path(URBANVORO_SOURCE_DIR) / rel
                                      : std::filesystem::path(URBANVORO_DATA_DIR) / rel;
  if (!std::filesystem::exists(p)) {
    state.SkipWithError("input not present");
    return;
  }
  const Domain d = load_domain(p);
  CaseConfig cfg;
  cfg.threads = threads;
  std::size_t iterations = 0, triangles = 0;
  bool converged = false;
  for (auto _ : state) {
    Refiner r(d, cfg);
    r.run();
    iterations = r.history().size();
    triangles = r.snapshot()->report.triangles;
    converged = r.converged();
  }
  state.counters["iterations"] = static_cast<double>(iterations);
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["converged"] = converged ? 1 : 0;
}
#define URBANVORO_CONVERGENCE_BENCH(name, path)                              \
  BENCHMARK_CAPTURE(BM_RefineToConvergence, name##_1t, std::string(path), 1) \
      ->Repetitions(5)                                                       \
      ->ReportAggregatesOnly(true)                                           \
      ->Unit(benchmark::kMillisecond)                                        \
      ->UseRealTime();                                                       \
  BENCHMARK_CAPTURE(BM_RefineToConvergence, name##_2t, std::string(path), 2) \
      ->Repetitions(5)                                                       \
      ->ReportAggregatesOnly(true)                                           \
      ->Unit(benchmark::kMillisecond)                                        \
      ->UseRealTime()
URBANVORO_CONVERGENCE_BENCH(two_buildings, "assets/samples/two_buildings/two_buildings.obj");
URBANVORO_CONVERGENCE_BENCH(block_3x3_water, "city4cfd/block_3x3_water.obj");
URBANVORO_CONVERGENCE_BENCH(oblong, "plc/oblong.off");

}  // namespace

BENCHMARK_MAIN();
