// When the capture cycles start: every period_s on a monotonic clock, from the first. A cycle
// that starts late (the one before took longer than a period: a slow switch, a slow device)
// starts at once, and the slots it overran are skipped and counted rather than made up in a
// burst, so the cycles keep their phase.
#pragma once

#include <cstdint>

namespace shoal::camera {

class CaptureSchedule {
 public:
  // Throws std::invalid_argument unless period_s > 0 (and finite).
  CaptureSchedule(double period_s, double start_s);

  // When the next cycle is due.
  double next_s() const { return next_s_; }
  // A cycle has just been taken (at or after next_s()); `now_s` is when it ended.
  void advance(double now_s);
  // Slots skipped because a cycle overran.
  uint64_t skipped() const { return skipped_; }

 private:
  double period_s_;
  double next_s_;
  uint64_t skipped_ = 0;
};

}  // namespace shoal::camera
