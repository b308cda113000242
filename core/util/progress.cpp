#include "core/util/progress.h"

#include <algorithm>
#include <cmath>

namespace urbanvoro {

void ConsoleProgress::clear_line() {
  if (terminal_ && bar_drawn_) {
    std::fputs("\r\033[K", out_);
    bar_drawn_ = false;
  }
}

void ConsoleProgress::stage_begin(std::string_view stage) {
  stage_ = std::string(stage);
  last_ = std::chrono::steady_clock::now();
  if (terminal_) {
    stage_progress(0.0, "");
  } else {
    std::fprintf(out_, "%s ...\n", stage_.c_str());
    std::fflush(out_);
  }
}

void ConsoleProgress::stage_progress(double fraction, std::string_view detail) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (terminal_) {
    // Redraw at most 10 times a second, unless the bar moved visibly.
    if (bar_drawn_ && since < 0.1 && std::abs(fraction - last_fraction_) < 0.05) return;
    last_ = now;
    last_fraction_ = fraction;
    constexpr int kWidth = 30;
    std::string bar, percent;
    if (fraction >= 0) {
      const int filled = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * kWidth));
      bar = std::string(filled, '#') + std::string(kWidth - filled, '.');
      percent = std::to_string(static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100)) + "% ";
    } else {
      // Unknown length: a marker that moves with each update.
      static int tick = 0;
      bar = std::string(kWidth, '.');
      bar[tick++ % kWidth] = '#';
    }
    std::fprintf(out_, "\r\033[K%-8s [%s] %s%.*s", stage_.c_str(), bar.c_str(), percent.c_str(),
                 static_cast<int>(detail.size()), detail.data());
    bar_drawn_ = true;
    std::fflush(out_);
  } else {
    if (since < 2.0 || detail.empty()) return;
    last_ = now;
    if (fraction >= 0)
      std::fprintf(out_, "%s: %d%% %.*s\n", stage_.c_str(), static_cast<int>(fraction * 100),
                   static_cast<int>(detail.size()), detail.data());
    else
      std::fprintf(out_, "%s: %.*s\n", stage_.c_str(), static_cast<int>(detail.size()),
                   detail.data());
    std::fflush(out_);
  }
}

void ConsoleProgress::stage_end(std::string_view stage, double seconds) {
  clear_line();
  std::fprintf(out_, "%-8.*s done in %.2f s\n", static_cast<int>(stage.size()), stage.data(),
               seconds);
  std::fflush(out_);
}

void ConsoleProgress::note(std::string_view text) {
  clear_line();
  std::fprintf(out_, "%.*s\n", static_cast<int>(text.size()), text.data());
  std::fflush(out_);
}

}  // namespace urbanvoro
