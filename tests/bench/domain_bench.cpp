// Validation of a 1-million-triangle surface must take seconds, not minutes
// (issue 2). Surfaces are generated in code: a finely subdivided box
// (axis-aligned, many coplanar neighbours: the worst case for the coplanar
// branch of the face-pair test) and nested boxes (the shell-nesting test).
//   cmake -B build -DURBANVORO_BUILD_BENCH=ON && cmake --build build --target domain_bench
//   build/bench/domain_bench
#include <benchmark/benchmark.h>

#include "core/domain/domain.h"
#include "tests/unit/domain_shapes.h"

namespace {

using namespace urbanvoro;

// 6 sides × 2 × 289² = 1 002 252 triangles.
const TriangleSoup& box_1m() {
  static const TriangleSoup s = [] {
    TriangleSoup soup;
    test::add_box(soup, {0, 0, 0}, {100, 80, 60}, "Walls", false, 289);
    return soup;
  }();
  return s;
}

// A domain box with 100 floating buildings, ≈ 1 M triangles in all.
const TriangleSoup& city_1m() {
  static const TriangleSoup s = [] {
    TriangleSoup soup;
    test::add_box(soup, {0, 0, 0}, {1000, 1000, 300}, "Box", true, 250);
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j)
        test::add_box(soup, {50.0 + 90 * i, 50.0 + 90 * j, 1}, {90.0 + 90 * i, 90.0 + 90 * j, 41},
                      "Buildings", false, 18);
    return soup;
  }();
  return s;
}

void report(benchmark::State& state, const TriangleSoup& soup, const ValidationResult& r) {
  state.counters["triangles"] = static_cast<double>(soup.triangles.size());
  state.counters["valid"] = r.valid() ? 1 : 0;
  state.counters["shells"] = static_cast<double>(r.domain.shell_count);
}

void BM_ValidateBox1M(benchmark::State& state) {
  const TriangleSoup& soup = box_1m();
  ValidationResult r;
  for (auto _ : state) r = validate(soup);
  report(state, soup, r);
}
BENCHMARK(BM_ValidateBox1M)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ValidateBox1M_TopologyOnly(benchmark::State& state) {
  const TriangleSoup& soup = box_1m();
  ValidationOptions o;
  o.check_self_intersections = false;
  ValidationResult r;
  for (auto _ : state) r = validate(soup, o);
  report(state, soup, r);
}
BENCHMARK(BM_ValidateBox1M_TopologyOnly)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ValidateBox1M_Sequential(benchmark::State& state) {
  const TriangleSoup& soup = box_1m();
  ValidationOptions o;
  o.parallel = false;
  ValidationResult r;
  for (auto _ : state) r = validate(soup, o);
  report(state, soup, r);
}
BENCHMARK(BM_ValidateBox1M_Sequential)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_ValidateCity1M(benchmark::State& state) {
  const TriangleSoup& soup = city_1m();
  ValidationResult r;
  for (auto _ : state) r = validate(soup);
  report(state, soup, r);
}
BENCHMARK(BM_ValidateCity1M)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
