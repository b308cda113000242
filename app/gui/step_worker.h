#pragma once
// DESIGN.md "Threading model of the GUI": the stepping engine (the Refiner)
// lives on a worker thread; each finished step publishes an immutable result
// that the UI thread collects once per frame. The UI never waits for a step:
// every call here only takes a mutex for a few instructions.
//
// `Session` is the engine seen through a small interface (so the worker is
// tested with a stand-in and the GUI runs the real Refiner):
//   using Item = ...;          // what one step publishes (report + snapshot)
//   Item step();               // one iteration; may throw
//   bool finished() const;     // converged / nothing more to do
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/util/errors.h"

namespace urbanvoro::gui {

template <class Session>
class StepWorker {
 public:
  using Item = typename Session::Item;
  /// Builds the session on the worker thread (building it may be slow: the
  /// refiner computes the initial sphere radii). `cancel` turns true when the
  /// worker is destroyed or interrupt() is called; a long step may poll it and
  /// throw Cancelled (after an interrupt the session must be as before the step).
  using Factory = std::function<std::unique_ptr<Session>(const std::atomic<bool>& cancel)>;

  struct Status {
    bool ready = false;     // the session exists
    bool busy = false;      // a step is running or queued
    bool finished = false;  // the session has nothing more to do
    long queued = 0;        // steps still to run (-1: until finished)
    long interrupted = 0;   // steps cancelled by interrupt() so far
    std::string error;      // what stopped the session, if anything
  };

  explicit StepWorker(Factory factory) : thread_([this, f = std::move(factory)] { loop(f); }) {}
  ~StepWorker() {
    request_stop();
    thread_.join();
  }
  /// Asks the thread to end (a long step sees `cancel`) without waiting for it.
  void request_stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      cancel_ = true;
    }
    wake_.notify_all();
  }
  /// The thread has ended: destroying the worker now does not wait.
  bool stopped() const { return exited_; }
  StepWorker(const StepWorker&) = delete;
  StepWorker& operator=(const StepWorker&) = delete;

  /// Queues `n` more steps.
  void step(long n) {
    if (n <= 0) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (queued_ >= 0) queued_ += n;
      if (!stop_ && !stepping_) cancel_ = false;  // an interrupt is over
    }
    wake_.notify_all();
  }
  /// Steps until the session is finished (or paused).
  void run() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queued_ = -1;
      if (!stop_ && !stepping_) cancel_ = false;
    }
    wake_.notify_all();
  }
  /// Stops after the step in progress.
  void pause() {
    std::lock_guard<std::mutex> lock(mutex_);
    queued_ = 0;
  }
  /// Stops the step in progress too (the session throws Cancelled from it);
  /// the worker stays, and the next step() or run() goes on from there.
  void interrupt() {
    std::lock_guard<std::mutex> lock(mutex_);
    queued_ = 0;
    if (stepping_) cancel_ = true;
  }
  /// Everything published since the last call, oldest first.
  std::vector<Item> take_published() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Item> out;
    out.swap(published_);
    return out;
  }
  Status status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    Status s;
    s.ready = ready_;
    s.busy = stepping_ || (queued_ != 0 && !finished_ && error_.empty());
    s.finished = finished_;
    s.queued = queued_;
    s.interrupted = interrupted_;
    s.error = error_;
    return s;
  }

 private:
  void loop(const Factory& factory) {
    struct MarkExit {
      std::atomic<bool>& flag;
      ~MarkExit() { flag = true; }
    } mark{exited_};
    std::unique_ptr<Session> session;
    try {
      session = factory(cancel_);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ready_ = true;
      finished_ = session->finished();
    }
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || (queued_ != 0 && !finished_); });
        if (stop_) return;
        stepping_ = true;
        cancel_ = false;  // an interrupt of an earlier step is over
      }
      try {
        Item item = session->step();
        const bool done = session->finished();
        std::lock_guard<std::mutex> lock(mutex_);
        published_.push_back(std::move(item));
        finished_ = done;
        if (queued_ > 0) --queued_;
        if (done) queued_ = 0;
        stepping_ = false;
      } catch (const Cancelled&) {
        std::lock_guard<std::mutex> lock(mutex_);
        stepping_ = false;
        if (stop_) return;  // the worker is being destroyed
        queued_ = 0;        // interrupted: the session is as before the step
        interrupted_ += 1;
        continue;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = e.what();
        queued_ = 0;
        stepping_ = false;
        finished_ = true;
        return;
      }
    }
  }

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> exited_{false};
  bool stop_ = false, ready_ = false, stepping_ = false, finished_ = false;
  long queued_ = 0;
  long interrupted_ = 0;
  std::string error_;
  std::vector<Item> published_;
  std::thread thread_;  // last: starts after every other member exists
};

}  // namespace urbanvoro::gui
