#include "shoal/controller/lockstep.h"

#include <limits>

namespace shoal::controller {

bool InputPairer::emit(int64_t utime, int64_t tick, bool with_estimate, Cycle* out) {
  out->utime = utime;
  out->tick = tick;
  out->with_estimate = with_estimate;
  out->has_depth = has_depth_;
  out->depth_m = depth_m_;
  if (tick >= 0) {
    last_tick_ = tick;
    depth_pending_ = false;
    if (est_pending_ && est_tick_ <= tick) est_pending_ = false;
  }
  return true;
}

bool InputPairer::on_depth(int64_t utime, int64_t tick, double depth_m, double wall_s,
                           Cycle* out) {
  if (!heard_anything_) {
    heard_anything_ = true;
    last_est_wall_s_ = wall_s;
  }
  if (tick >= 0 && tick <= last_tick_) {
    ++dropped_;
    return false;
  }
  has_depth_ = true;
  depth_m_ = depth_m;
  if (!follower_) return emit(utime, tick, false, out);
  if (tick < 0) {
    if (wall_s - last_est_wall_s_ > timeout_s_) {
      ++timeouts_;
      return emit(utime, tick, false, out);
    }
    return false;
  }
  if (est_pending_ && est_tick_ == tick) return emit(utime, tick, true, out);
  if (!depth_pending_) wait_since_s_ = wall_s;  // a newer depth keeps the older wait's start
  depth_pending_ = true;
  depth_tick_ = tick;
  depth_utime_ = utime;
  return false;
}

bool InputPairer::on_estimate(int64_t utime, int64_t tick, double wall_s, Cycle* out) {
  heard_anything_ = true;
  last_est_wall_s_ = wall_s;
  if (!follower_) return false;
  if (tick < 0) return emit(utime, tick, true, out);
  if (tick <= last_tick_ || (depth_pending_ && tick < depth_tick_)) {
    ++dropped_;
    return false;
  }
  if (depth_pending_ && tick == depth_tick_) return emit(depth_utime_, tick, true, out);
  est_pending_ = true;
  est_tick_ = tick;
  return false;
}

double InputPairer::next_timeout_s() const {
  if (!follower_ || !depth_pending_) return std::numeric_limits<double>::infinity();
  return wait_since_s_ + timeout_s_;
}

bool InputPairer::on_wall(double wall_s, Cycle* out) {
  if (!follower_ || !depth_pending_ || wall_s - wait_since_s_ <= timeout_s_) return false;
  ++timeouts_;
  return emit(depth_utime_, depth_tick_, false, out);
}

}  // namespace shoal::controller
