// Assembly of City4CFD's raw Delft output (issue 5): seconds per assembly
// and peak resident memory of the process (getrusage, so run one benchmark
// per process for a per-input figure). Run:
//   build/bench/assemble_bench --benchmark_filter='LoD22/'
// LoD2.2 assembles into a valid domain with all 150 buildings (touching
// groups offset by 1 mm, building 55 repaired): counters valid = 1,
// buildings_skipped = 0, buildings_offset, sealed_pockets.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <filesystem>

#include "core/assemble/assemble.h"
#include "core/io/read.h"

namespace {

const std::filesystem::path kData = URBANVORO_DATA_DIR;

void run(benchmark::State& state, const std::filesystem::path& input, bool skip) {
  const urbanvoro::TriangleSoup soup = urbanvoro::read_surface({input});
  urbanvoro::AssembleOptions options;
  options.skip_bad_buildings = skip;
  bool valid = false;
  std::size_t out = 0, skipped = 0, holes = 0, collapsed = 0, problems = 0, offset = 0, pockets = 0,
              repaired = 0;
  double volume = 0;
  for (auto _ : state) {
    const urbanvoro::AssembleResult r = urbanvoro::assemble(soup, options);
    valid = r.valid();
    out = r.report.triangles_out;
    skipped = r.report.buildings_skipped;
    holes = r.report.holes_closed;
    collapsed = r.report.collapse.collapsed;
    problems = r.report.problems.size();
    offset = r.report.buildings_offset;
    pockets = r.report.sealed_pockets_filled;
    repaired = r.report.buildings_repaired;
    volume = r.report.volume_after;
    benchmark::DoNotOptimize(out);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["triangles_in"] = static_cast<double>(soup.triangles.size());
  state.counters["triangles_out"] = static_cast<double>(out);
  state.counters["valid"] = valid ? 1 : 0;
  state.counters["buildings_skipped"] = static_cast<double>(skipped);
  state.counters["gaps_closed"] = static_cast<double>(holes);
  state.counters["edges_collapsed"] = static_cast<double>(collapsed);
  state.counters["buildings_reported"] = static_cast<double>(problems);
  state.counters["buildings_offset"] = static_cast<double>(offset);
  state.counters["buildings_repaired"] = static_cast<double>(repaired);
  state.counters["sealed_pockets"] = static_cast<double>(pockets);
  state.counters["volume_after"] = volume;
  state.counters["peak_MiB"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
}

void BM_AssembleDelftLoD22(benchmark::State& state) {
  run(state, kData / "real/delft_city4cfd/Delft_lod22.obj", false);
}
BENCHMARK(BM_AssembleDelftLoD22)->Unit(benchmark::kSecond)->Iterations(1);

void BM_AssembleDelftLoD22SkipBad(benchmark::State& state) {
  run(state, kData / "real/delft_city4cfd/Delft_lod22.obj", true);
}
BENCHMARK(BM_AssembleDelftLoD22SkipBad)->Unit(benchmark::kSecond)->Iterations(1);

void BM_AssembleDelftLoD12(benchmark::State& state) {
  run(state, kData / "real/delft_city4cfd/Delft_lod12.obj", false);
}
BENCHMARK(BM_AssembleDelftLoD12)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
