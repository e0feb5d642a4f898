// Progress on stderr for long runs: "label  done/total  rate/s  ETA".
// Quiet when stderr is not a terminal (logs and CI stay clean).
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace hindsight {

class Progress {
 public:
  /// `total` units of work; `unit` names them ("scenes"). `enabled` forces the
  /// display on or off; by default it is on only when stderr is a terminal.
  Progress(std::string label, std::size_t total, std::string unit, int enabled = -1);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Marks `n` more units done (thread-safe); redraws at most 10 times a second.
  void Advance(std::size_t n = 1);
  /// Draws the final line (if enabled) and stops drawing.
  void Finish();

  std::size_t done() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return done_;
  }
  double ElapsedSeconds() const;

 private:
  void Draw(bool final_line);

  std::string label_;
  std::size_t total_;
  std::string unit_;
  bool enabled_;
  bool finished_ = false;
  std::size_t done_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  mutable std::mutex mutex_;
};

/// Formats seconds as "1h02m", "3m05s" or "12.3s".
std::string FormatDuration(double seconds);

}  // namespace hindsight
