#include "shoal/camera/schedule.h"

#include <cmath>
#include <stdexcept>

namespace shoal::camera {

CaptureSchedule::CaptureSchedule(double period_s, double start_s)
    : period_s_(period_s), next_s_(start_s) {
  if (!(period_s > 0.0) || !std::isfinite(period_s)) {
    throw std::invalid_argument("the capture period must be a positive number of seconds");
  }
}

void CaptureSchedule::advance(double now_s) {
  next_s_ += period_s_;
  if (now_s > next_s_) {
    // The slot it overran into starts at once; those wholly behind it are skipped.
    const double behind = std::floor((now_s - next_s_) / period_s_);
    skipped_ += static_cast<uint64_t>(behind);
    next_s_ += behind * period_s_;
  }
}

}  // namespace shoal::camera
