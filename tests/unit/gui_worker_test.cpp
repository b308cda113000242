// The stepping worker (DESIGN.md threading model) with a stand-in session:
// calls return at once while steps run, results arrive in order, pause and
// destruction stop it, and an engine error is reported instead of crashing.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>

#include "app/gui/step_worker.h"

namespace urbanvoro::gui {
namespace {

using namespace std::chrono_literals;

struct CountingSession {
  using Item = std::shared_ptr<const int>;  // an immutable "snapshot": the iteration number
  int done = 0, limit;
  std::chrono::milliseconds per_step;
  const std::atomic<bool>* cancel;
  int fail_at = -1;
  Item step() {
    for (auto t = 0ms; t < per_step; t += 1ms) {
      if (*cancel) throw Cancelled();
      std::this_thread::sleep_for(1ms);
    }
    if (done == fail_at) throw std::runtime_error("sphere radius below the floor at vertex 7");
    return std::make_shared<const int>(++done);
  }
  bool finished() const { return done >= limit; }
};

template <class W>
bool wait_until(W& w, std::function<bool(const typename W::Status&)> pred) {
  for (int i = 0; i < 2000; ++i) {
    if (pred(w.status())) return true;
    std::this_thread::sleep_for(1ms);
  }
  return false;
}

auto factory(int limit, std::chrono::milliseconds per_step, int fail_at = -1) {
  return [=](const std::atomic<bool>& cancel) {
    auto s = std::make_unique<CountingSession>();
    s->limit = limit;
    s->per_step = per_step;
    s->cancel = &cancel;
    s->fail_at = fail_at;
    return s;
  };
}

TEST(GuiWorker, StepsArriveInOrderAndTheCallsDoNotWait) {
  StepWorker<CountingSession> w(factory(100, 20ms));
  const auto t0 = std::chrono::steady_clock::now();
  w.step(3);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10ms);  // the UI thread did not wait
  ASSERT_TRUE(wait_until(w, [](auto& s) { return s.ready && !s.busy; }));
  const auto items = w.take_published();
  ASSERT_EQ(items.size(), 3u);
  EXPECT_EQ(*items[0], 1);
  EXPECT_EQ(*items[2], 3);
  EXPECT_TRUE(w.take_published().empty());
}

TEST(GuiWorker, RunStopsWhenTheSessionIsFinished) {
  StepWorker<CountingSession> w(factory(5, 1ms));
  w.run();
  ASSERT_TRUE(wait_until(w, [](auto& s) { return s.finished && !s.busy; }));
  EXPECT_EQ(w.take_published().size(), 5u);
  w.step(3);  // nothing more to do
  std::this_thread::sleep_for(20ms);
  EXPECT_TRUE(w.take_published().empty());
}

TEST(GuiWorker, PauseStopsAfterTheStepInProgress) {
  StepWorker<CountingSession> w(factory(1000, 5ms));
  w.run();
  ASSERT_TRUE(wait_until(w, [](auto& s) { return s.ready; }));
  std::this_thread::sleep_for(30ms);
  w.pause();
  ASSERT_TRUE(wait_until(w, [](auto& s) { return !s.busy; }));
  const auto n = w.take_published().size();
  EXPECT_GT(n, 0u);
  EXPECT_LT(n, 1000u);
  std::this_thread::sleep_for(30ms);
  EXPECT_TRUE(w.take_published().empty());  // really paused
}

TEST(GuiWorker, DestroyingCancelsALongStepPromptly) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    StepWorker<CountingSession> w(factory(10, 10s));
    w.step(1);
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
}

TEST(GuiWorker, InterruptStopsTheStepInProgressAndTheWorkerGoesOn) {
  StepWorker<CountingSession> w(factory(10, 300ms));
  w.step(3);
  ASSERT_TRUE(wait_until(w, [](auto& s) { return s.ready && s.busy; }));
  std::this_thread::sleep_for(30ms);
  const auto t0 = std::chrono::steady_clock::now();
  w.interrupt();
  ASSERT_TRUE(wait_until(w, [](auto& s) { return !s.busy; }));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 150ms) << "waited for the step to finish";
  EXPECT_EQ(w.status().interrupted, 1);
  EXPECT_TRUE(w.status().error.empty());
  EXPECT_TRUE(w.take_published().empty());  // the interrupted step published nothing
  // The same session goes on; the interrupted step did not count.
  w.interrupt();  // nothing running: the next steps are not affected
  w.step(1);
  ASSERT_TRUE(wait_until(w, [](auto& s) { return !s.busy && s.queued == 0; }));
  const auto items = w.take_published();
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(*items[0], 1);
  EXPECT_EQ(w.status().interrupted, 1);
}

TEST(GuiWorker, AnEngineErrorIsReportedNotThrown) {
  StepWorker<CountingSession> w(factory(10, 1ms, /*fail_at=*/2));
  w.run();
  ASSERT_TRUE(wait_until(w, [](auto& s) { return !s.error.empty(); }));
  EXPECT_NE(w.status().error.find("vertex 7"), std::string::npos);
  EXPECT_EQ(w.take_published().size(), 2u);  // the steps before the failure are kept
  EXPECT_FALSE(w.status().busy);
}

}  // namespace
}  // namespace urbanvoro::gui
