// Wind case (issue 8): what writing it costs on top of a mesh. The patch
// summaries and the non-orthogonality walk every face once; the files are a
// few kilobytes whatever the mesh size. Box meshes of n^3 hex cells.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "core/windcase/wind_case.h"
#include "tests/unit/wind_box_mesh.h"

namespace {

using namespace urbanvoro;

PolyMesh box(int n) {
  windtest::BoxSpec s;
  s.nx = s.ny = s.nz = n;
  s.size = {1000, 1000, 300};
  s.single_sides = true;  // the split is part of the cost
  return windtest::make_box_mesh(s);
}

void BM_WindCaseInputs(benchmark::State& state) {
  const PolyMesh mesh = box(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    WindCaseInputs in = wind_case_inputs(mesh, WindParams{});
    benchmark::DoNotOptimize(in.max_non_orthogonality_deg);
  }
  state.counters["cells"] = static_cast<double>(mesh.cell_count);
}

void BM_PrepareAndWrite(benchmark::State& state) {
  const PolyMesh original = box(static_cast<int>(state.range(0)));
  const auto dir = std::filesystem::temp_directory_path() / "wind_bench_case";
  for (auto _ : state) {
    state.PauseTiming();
    PolyMesh mesh = original;
    state.ResumeTiming();
    prepare_wind_mesh(mesh, WindParams{});
    write_wind_case(dir, wind_case_inputs(mesh, WindParams{}));
  }
  std::filesystem::remove_all(dir);
  state.counters["cells"] = static_cast<double>(original.cell_count);
}

BENCHMARK(BM_WindCaseInputs)->Arg(20)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PrepareAndWrite)->Arg(20)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
