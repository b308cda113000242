// Reader throughput (issue 2): the 400k-triangle OpenFOAM windAroundBuildings
// OBJ (.gz), the 64k-triangle Delft City4CFD OBJ, the same as nine
// output_separately files, and merging with a tolerance. Run:
//   build/bench/io_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/io/read.h"

namespace {

const std::filesystem::path kData = URBANVORO_DATA_DIR;

void report(benchmark::State& state, const urbanvoro::TriangleSoup& s) {
  state.counters["triangles"] = static_cast<double>(s.triangles.size());
  state.counters["tri/s"] = benchmark::Counter(static_cast<double>(s.triangles.size()),
                                               benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ReadWindAroundBuildingsGz(benchmark::State& state) {
  urbanvoro::TriangleSoup s;
  for (auto _ : state) {
    s = urbanvoro::read_surface({kData / "real/openfoam_windAroundBuildings/buildings.obj.gz"});
    benchmark::DoNotOptimize(s.points.data());
  }
  report(state, s);
}
BENCHMARK(BM_ReadWindAroundBuildingsGz)->Unit(benchmark::kMillisecond);

// Parsing alone, from memory (no disk, no zlib).
void BM_ParseDelftObj(benchmark::State& state) {
  std::ifstream in(kData / "real/delft_city4cfd/Delft_lod12.obj", std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  urbanvoro::TriangleSoup s;
  for (auto _ : state) {
    s = urbanvoro::parse_obj(text, "Delft_lod12.obj");
    benchmark::DoNotOptimize(s.points.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
  report(state, s);
}
BENCHMARK(BM_ParseDelftObj)->Unit(benchmark::kMillisecond);

void BM_ReadDelftSeparateFolder(benchmark::State& state) {
  urbanvoro::TriangleSoup s;
  for (auto _ : state) {
    s = urbanvoro::read_surface({kData / "real/delft_city4cfd/lod12_separate"});
    benchmark::DoNotOptimize(s.points.data());
  }
  report(state, s);
}
BENCHMARK(BM_ReadDelftSeparateFolder)->Unit(benchmark::kMillisecond);

void BM_MergeWithTolerance(benchmark::State& state) {
  const urbanvoro::TriangleSoup base =
      urbanvoro::read_surface({kData / "real/openfoam_windAroundBuildings/buildings.obj.gz"});
  for (auto _ : state) {
    state.PauseTiming();
    urbanvoro::TriangleSoup s = base;
    state.ResumeTiming();
    urbanvoro::merge_vertices(s, 1e-3);
    benchmark::DoNotOptimize(s.points.data());
  }
  state.counters["points"] = static_cast<double>(base.points.size());
}
BENCHMARK(BM_MergeWithTolerance)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
