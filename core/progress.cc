#include "core/progress.h"

#include <unistd.h>

#include <cmath>

namespace org {

std::string FormatDuration(double seconds) {
  char buf[32];
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) {
    std::snprintf(buf, sizeof(buf), "%.1fs", seconds);
  } else if (seconds < 3600) {
    std::snprintf(buf, sizeof(buf), "%dm%02ds", static_cast<int>(seconds) / 60, static_cast<int>(seconds) % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%dh%02dm", static_cast<int>(seconds) / 3600,
                  (static_cast<int>(seconds) % 3600) / 60);
  }
  return buf;
}

Progress::Progress(std::string label, size_t total, ProgressOptions options)
    : label_(std::move(label)), total_(total), options_(options) {
  tty_ = options_.force_tty >= 0 ? options_.force_tty == 1 : ::isatty(STDERR_FILENO) != 0;
  start_ = last_print_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

double Progress::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::Add(size_t n, const std::string& note) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  if (!note.empty()) note_ = note;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if ((tty_ && since >= 0.1) || (!tty_ && since >= options_.interval_s)) {
    last_print_ = now;
    Print(false);
  }
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  Print(true);
}

void Progress::Print(bool final_line) {
  if (options_.quiet) return;
  const double elapsed = ElapsedSeconds();
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  std::string line = label_ + " ";
  char buf[160];
  if (total_ > 0) {
    const double frac = std::min(1.0, static_cast<double>(done_) / total_);
    if (tty_) {
      const int width = 24;
      const int filled = static_cast<int>(frac * width);
      line += "[" + std::string(filled, '#') + std::string(width - filled, ' ') + "] ";
    }
    std::snprintf(buf, sizeof(buf), "%zu/%zu (%3.0f%%)  %.2f/s", done_, total_, 100.0 * frac, rate);
    line += buf;
    if (final_line) {
      line += "  done in " + FormatDuration(elapsed);
    } else if (rate > 0) {
      line += "  ETA " + FormatDuration((total_ - std::min(done_, total_)) / rate);
    }
  } else {
    std::snprintf(buf, sizeof(buf), "%zu  %.2f/s", done_, rate);
    line += buf;
    if (final_line) line += "  done in " + FormatDuration(elapsed);
  }
  if (!note_.empty()) line += "  " + note_;
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

}  // namespace org
