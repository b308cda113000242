// Interior sampling (sample_interior, thesis §4.3) on a real case: the input
// is loaded, validated and refined once, then the seeds stage's sampling runs
// REPS times with the fast evaluation and REPS times with the reference
// evaluation (InteriorTuning::reference_evaluation: the straightforward
// order, every candidate's sizing field, all 27 cells per grid level),
// alternating so both see the same machine load. Prints the median seconds
// of each, and fails (exit 1) unless both give the same sites, bit for bit,
// in the same order, with the same statistics.
//
//   build/bench/seeds_interior_bench CASE.json|SURFACE [REPS=3] [fast-only]
//
// With fast-only the reference is not run (on full Delft it takes minutes).
// Measured figures: README "Performance".
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/config/case_file.h"
#include "core/domain/domain.h"
#include "core/pipeline/pipeline.h"
#include "core/refine/refiner.h"
#include "core/seeds/interior.h"

namespace {

using namespace urbanvoro;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0);
}

bool same_stats(const InteriorStats& a, const InteriorStats& b) {
  return a.candidates == b.candidates && a.rejected_outside_domain == b.rejected_outside_domain &&
         a.rejected_in_sphere == b.rejected_in_sphere &&
         a.rejected_too_close == b.rejected_too_close && a.transition_sites == b.transition_sites &&
         a.lattice_sites == b.lattice_sites && a.vertex_sites == b.vertex_sites &&
         a.far_spacing == b.far_spacing;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CASE.json|SURFACE [REPS=3] [fast-only]\n", argv[0]);
    return 2;
  }
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const bool fast_only = argc > 3 && std::string(argv[3]) == "fast-only";
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };

  const CaseConfig config = load_case_or_input(argv[1]);
  ValidationResult v = validate(load_stage(config));
  if (!v.valid()) {
    std::fprintf(stderr, "%s: not a valid domain (run urbanvoro check)\n", argv[1]);
    return 2;
  }
  const auto t_refine = Clock::now();
  Refiner refiner(v.domain, config);
  refiner.run(config.limits.max_iterations);
  const auto snapshot = refiner.snapshot();
  std::printf("%s: %zu refined triangles, %zu seed pairs, converged %d, refined in %.1f s\n",
              argv[1], snapshot->surface.triangles.size(), snapshot->seed_pairs.size(),
              int(refiner.converged()), seconds(t_refine));

  std::vector<double> t_fast, t_ref;
  std::vector<Vec3> fast, ref;
  InteriorStats st_fast, st_ref;
  for (int r = 0; r < reps; ++r) {
    for (const bool reference : {false, true}) {
      if (reference && fast_only) continue;
      InteriorTuning tuning;
      tuning.reference_evaluation = reference;
      InteriorStats st;
      std::vector<std::int32_t> site_vertex;
      const auto t0 = Clock::now();
      std::vector<Vec3> sites =
          sample_interior(snapshot->surface, snapshot->seed_pairs, config.interior,
                          config.random_seed, tuning, &st, {}, &site_vertex);
      (reference ? t_ref : t_fast).push_back(seconds(t0));
      (reference ? ref : fast) = std::move(sites);
      (reference ? st_ref : st_fast) = st;
    }
  }
  std::printf(
      "sites %zu (candidates %zu: %zu outside, %zu too close, %zu in a sphere), far spacing %g\n",
      fast.size(), st_fast.candidates, st_fast.rejected_outside_domain, st_fast.rejected_too_close,
      st_fast.rejected_in_sphere, st_fast.far_spacing);
  std::printf("fast      median %.3f s of %d runs\n", median(t_fast), reps);
  if (fast_only) return 0;
  std::printf("reference median %.3f s of %d runs (%.1fx)\n", median(t_ref), reps,
              median(t_ref) / median(t_fast));
  if (!same_bits(fast, ref) || !same_stats(st_fast, st_ref)) {
    std::printf("DIFFERENT: fast %zu sites, reference %zu sites\n", fast.size(), ref.size());
    return 1;
  }
  std::printf("same sites, bit for bit, and the same statistics\n");
  return 0;
}
