#pragma once

// Progress of a long loop, for people watching a terminal or reading a log.
//
// On a TTY: one self-overwriting line "label [#####     ] 42/100  3.1/s  ETA 19s".
// Otherwise (logs, CI): a plain line at most every `interval_s` seconds and
// one at the end. Quiet mode prints nothing. Thread safe: Add() may be
// called from worker threads.

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace org {

struct ProgressOptions {
  // Print nothing at all (the command's --quiet).
  bool quiet = false;
  // Seconds between plain lines when stderr is not a terminal.
  double interval_s = 5.0;
  // Force the TTY style on or off; by default detected from stderr.
  int force_tty = -1;  // -1 detect, 0 plain, 1 tty
};

class Progress {
 public:
  // `total` may be 0 when unknown (then only count and rate are shown).
  Progress(std::string label, size_t total, ProgressOptions options = {});
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Counts `n` more items done; `note` (optional) is shown after the counter.
  void Add(size_t n = 1, const std::string& note = "");
  // Prints the final line (also done by the destructor).
  void Finish();

  size_t done() const { return done_; }
  double ElapsedSeconds() const;

 private:
  void Print(bool final_line);

  std::string label_;
  size_t total_;
  ProgressOptions options_;
  bool tty_ = false;
  bool finished_ = false;
  size_t done_ = 0;
  std::string note_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  std::mutex mutex_;
};

// Formats seconds as "1h02m", "3m05s", "12.3s".
std::string FormatDuration(double seconds);

}  // namespace org
