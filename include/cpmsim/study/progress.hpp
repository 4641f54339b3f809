#pragma once
/// \file progress.hpp
/// One progress bar for a whole long command (sweep, montecarlo, tune, postures, validate): jobs
/// done of the total (known or estimated, re-estimated as the command learns more), the current
/// job's label and the time left, on one line of a terminal. Shared by the command's phases and
/// batches (BatchOptions::overall); thread-safe; draws nothing unless its stream is a terminal.

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>

namespace cpmsim {

class Progress {
 public:
  /// Draws on `out` if it is a terminal (isatty), or always with `force` (a test's stream).
  explicit Progress(std::FILE* out = stderr, bool force = false);
  ~Progress();  ///< finish()
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Whether anything is drawn.
  bool enabled() const { return enabled_; }
  /// Starts the whole: `total` jobs (an estimate if not known), the first label; starts the clock.
  void begin(std::size_t total, std::string label = "");
  /// A new estimate of the total (at least the jobs already done).
  void set_total(std::size_t total);
  /// The current job's or phase's label ("posture 3/8: tuning pd_gravity").
  void set_label(std::string label);
  /// `n` more jobs done; redraws at most ten times a second (and at the end).
  void advance(std::size_t n = 1);
  /// Ends the line (once); called by the destructor.
  void finish();

  std::size_t done() const;
  std::size_t total() const;
  /// The line as drawn, without the carriage return: bar, percent, done/total, label, time left.
  std::string line() const;

 private:
  std::string line_locked(std::chrono::steady_clock::time_point now) const;
  void draw_locked(std::chrono::steady_clock::time_point now);

  std::FILE* out_;
  bool enabled_;
  bool drawn_ = false;
  bool dirty_ = false;  // changed since the last draw
  bool finished_ = false;
  std::size_t total_ = 0;
  std::size_t done_ = 0;
  std::string label_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_{};
  mutable std::mutex mutex_;
};

}  // namespace cpmsim
