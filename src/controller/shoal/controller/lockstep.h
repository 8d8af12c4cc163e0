// Pairs a robot's depth readings and leader estimates into control cycles for the process
// shell. Pure logic: the shell feeds events with a monotonic wall time and steps the controller
// when told. The lockstep rule (simulator, tick >= 0): one cycle per tick k, once the depth of
// tick k (leaders) or the depth and the estimate of tick k (followers) are in; a follower whose
// estimate has not come timeout_s after its depth steps without one. On hardware (tick == -1)
// leaders step on every depth and followers on every estimate, with the latest depth; a follower
// that has heard no estimate for timeout_s steps without one on each depth.
#pragma once

#include <cstdint>

namespace shoal::controller {

struct Cycle {
  int64_t utime = 0;
  int64_t tick = -1;
  bool with_estimate = false;  // pass the latest estimate; otherwise nullptr (lost policy)
  bool has_depth = false;
  double depth_m = 0.0;
};

class InputPairer {
 public:
  InputPairer(bool follower, double timeout_s) : follower_(follower), timeout_s_(timeout_s) {}

  // Each returns true and fills *out when a cycle is due.
  bool on_depth(int64_t utime, int64_t tick, double depth_m, double wall_s, Cycle* out);
  bool on_estimate(int64_t utime, int64_t tick, double wall_s, Cycle* out);
  bool on_wall(double wall_s, Cycle* out);  // timeouts
  // The wall time at which on_wall would next step a cycle; +infinity when none waits.
  double next_timeout_s() const;
  // A follower's depth waits for the estimate of its tick. After the simulator's final tick the
  // shell leaves at once when nothing waits: in lockstep every due robot has answered by then.
  bool waiting() const { return follower_ && depth_pending_; }

  int64_t last_tick() const { return last_tick_; }
  uint64_t timeouts() const { return timeouts_; }
  uint64_t dropped() const { return dropped_; }  // late or duplicate inputs ignored

 private:
  bool emit(int64_t utime, int64_t tick, bool with_estimate, Cycle* out);

  bool follower_;
  double timeout_s_;
  bool has_depth_ = false;
  double depth_m_ = 0.0;
  // Lockstep: the depth of the oldest unanswered tick, and the estimate waiting for its depth.
  bool depth_pending_ = false;
  int64_t depth_tick_ = -1, depth_utime_ = 0;
  double wait_since_s_ = 0.0;
  bool est_pending_ = false;
  int64_t est_tick_ = -1;
  // Hardware: when the last estimate came (or the first event, before any).
  bool heard_anything_ = false;
  double last_est_wall_s_ = 0.0;
  int64_t last_tick_ = -1;
  uint64_t timeouts_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace shoal::controller
