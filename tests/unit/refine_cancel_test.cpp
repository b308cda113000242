// Cancelling inside a refinement iteration (issue 6: "cancel interrupts a
// running step"): the step stops within its long loops, and the refiner is
// left exactly at the previous completed iteration, so nothing is lost and
// the next step redoes the cancelled one bit for bit.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "core/util/errors.h"
#include "refine_fixtures.h"

namespace urbanvoro {
namespace {

using Clock = std::chrono::steady_clock;

CaseConfig fine_box_config() {
  CaseConfig c;
  // Small triangles on a coarse box: every iteration splits, so each step is
  // long enough (tens of milliseconds) to be interrupted in the middle.
  c.patch_defaults.max_triangle_area = 0.01;
  return c;
}

void expect_same_state(const RefinementSnapshot& a, const RefinementSnapshot& b) {
  EXPECT_EQ(a.report.iteration, b.report.iteration);
  EXPECT_EQ(a.report.triangles, b.report.triangles);
  EXPECT_EQ(a.report.uncovered_triangles, b.report.uncovered_triangles);
  EXPECT_EQ(a.report.split_triangles, b.report.split_triangles);
  ASSERT_EQ(a.surface.vertices.size(), b.surface.vertices.size());
  for (std::size_t v = 0; v < a.surface.vertices.size(); ++v) {
    ASSERT_EQ(a.surface.vertices[v].x, b.surface.vertices[v].x) << "vertex " << v;
    ASSERT_EQ(a.surface.vertices[v].y, b.surface.vertices[v].y) << "vertex " << v;
    ASSERT_EQ(a.surface.vertices[v].z, b.surface.vertices[v].z) << "vertex " << v;
    ASSERT_EQ(a.surface.radius[v], b.surface.radius[v]) << "radius " << v;
  }
  ASSERT_EQ(a.surface.triangles, b.surface.triangles);
}

TEST(RefineCancel, ASetFlagStopsTheStepAndChangesNothing) {
  const Domain d = testing::box_domain({0, 0, 0}, {10, 10, 10});
  Refiner r(d, fine_box_config());
  r.step();
  const auto before = r.snapshot();
  std::atomic<bool> cancel{true};
  EXPECT_THROW(r.step(&cancel), Cancelled);
  EXPECT_EQ(r.snapshot(), before);
  EXPECT_EQ(r.history().size(), 1u);
  EXPECT_FALSE(r.finished());
}

TEST(RefineCancel, ACancelInTheMiddleOfAStepRestoresThePreviousIteration) {
  const Domain d = testing::box_domain({0, 0, 0}, {10, 10, 10});
  const CaseConfig cfg = fine_box_config();
  // The reference: the same refinement, never cancelled, one iteration ahead.
  Refiner ref(d, cfg), r(d, cfg);
  double seconds = 0;
  ref.step();
  // Step until one iteration takes long enough to hit it in the middle.
  while (seconds < 0.06 && !ref.finished() && ref.history().size() < 30) {
    const auto t0 = Clock::now();
    ref.step();
    seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    r.step();
  }
  ASSERT_EQ(r.history().size() + 1, ref.history().size());
  // Cancel after a fraction of a step's time (a loaded machine may finish a
  // step first: then both go one iteration on and the next fraction is tried).
  int cancels = 0;
  for (double fraction : {0.5, 0.35, 0.2, 0.1, 0.05, 0.0}) {
    if (ref.finished() || cancels > 0) break;
    const auto before = r.snapshot();
    const std::size_t iterations = r.history().size();
    std::atomic<bool> cancel{false};
    std::thread canceller([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds * fraction));
      cancel = true;
    });
    bool cancelled = false;
    try {
      r.step(&cancel);
    } catch (const Cancelled&) {
      cancelled = true;
    }
    canceller.join();
    if (cancelled) {
      ++cancels;
      // Nothing of the cancelled step is visible ...
      EXPECT_EQ(r.snapshot(), before) << "cancelled at " << fraction;
      EXPECT_EQ(r.history().size(), iterations);
      EXPECT_FALSE(r.finished());
      // ... and the next step is the one the reference made.
      r.step();
    }
    expect_same_state(*r.snapshot(), *ref.snapshot());
    ASSERT_EQ(r.history().size(), ref.history().size());
    ref.step();
  }
  EXPECT_GE(cancels, 1) << "no step was ever interrupted";
}

}  // namespace
}  // namespace urbanvoro
