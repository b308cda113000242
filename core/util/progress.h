#pragma once
// How long work tells the outside how far it is (DESIGN.md, "Long jobs show
// progress and can be cancelled"): the pipeline reports stage by stage; the
// CLI draws a bar on a terminal or plain lines in a log, the GUI a widget.
#include <chrono>
#include <cstdio>
#include <string>
#include <string_view>

namespace urbanvoro {

/// Observer of a staged job. Called from the thread that runs the job.
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  virtual void stage_begin(std::string_view stage) = 0;
  /// `fraction` in [0, 1], or negative when the stage cannot tell (refinement
  /// runs until convergence); `detail` is a short status ("iteration 4: 12
  /// uncovered of 5210 triangles").
  virtual void stage_progress(double fraction, std::string_view detail) = 0;
  virtual void stage_end(std::string_view stage, double seconds) = 0;
  /// A remark between stages (a validation warning, a non-converged region).
  virtual void note(std::string_view text) = 0;
};

/// Discards everything (`--quiet`).
class NullProgress final : public ProgressSink {
 public:
  void stage_begin(std::string_view) override {}
  void stage_progress(double, std::string_view) override {}
  void stage_end(std::string_view, double) override {}
  void note(std::string_view) override {}
};

/// A bar redrawn in place on a terminal (at most 10 times a second), or plain
/// lines for logs (begin, at most one progress line every 2 s, end).
class ConsoleProgress final : public ProgressSink {
 public:
  ConsoleProgress(std::FILE* out, bool terminal) : out_(out), terminal_(terminal) {}
  void stage_begin(std::string_view stage) override;
  void stage_progress(double fraction, std::string_view detail) override;
  void stage_end(std::string_view stage, double seconds) override;
  void note(std::string_view text) override;

 private:
  void clear_line();
  std::FILE* out_;
  bool terminal_;
  std::string stage_;
  bool bar_drawn_ = false;
  double last_fraction_ = 0;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace urbanvoro
