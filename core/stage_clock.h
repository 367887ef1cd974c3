#pragma once
// Wall time per pipeline stage, for the report's timings_ms.

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace sketchbone {

/// Milliseconds since t.
inline double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

class StageClock {
 public:
  explicit StageClock(std::vector<std::pair<std::string, double>>* out) : out_(out) {}
  /// Records the time since the last lap (or construction) under `stage`.
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    out_->emplace_back(stage, std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }

 private:
  std::vector<std::pair<std::string, double>>* out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace sketchbone
