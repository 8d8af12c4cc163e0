// What the in-process and bus drivers share: stage timing, the messages they build, the sensors
// they publish each stop, the progress line. Internal to shoal_sim.
#pragma once

#include <Eigen/Core>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "outbox.h"
#include "shoal/depth_t.hpp"
#include "shoal/image_t.hpp"
#include "shoal/led_rays_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/run_info_t.hpp"
#include "shoal/run_summary_t.hpp"
#include "shoal/scenario.h"
#include "shoal/sim/engine.h"
#include "shoal/sim/run.h"
#include "shoal/tick_t.hpp"
#include "shoal/truth_t.hpp"

namespace shoal::sim {

using SteadyClock = std::chrono::steady_clock;

inline double seconds_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

// The loop's wall and CPU time: from its construction (the loop's start) to finish() (its end),
// each told to RunOptions::on_loop.
class LoopClock {
 public:
  explicit LoopClock(const RunOptions& opt);
  void finish(RunStats* st) const;

 private:
  const RunOptions& opt_;
  SteadyClock::time_point t0_;
  double cpu0_;
};

// Accumulates wall time into one of RunStats' stages while in scope.
class StageTimer {
 public:
  StageTimer(RunStats* st, const char* stage) : st_(st), stage_(stage), t0_(SteadyClock::now()) {}
  ~StageTimer() { st_->stage_s[stage_] += seconds_since(t0_); }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  RunStats* st_;
  const char* stage_;
  SteadyClock::time_point t0_;
};

// Messages reused every stop: nothing is allocated per tick once they have grown.
struct Scratch {
  depth_t depth;
  led_rays_t rays;
  truth_t truth;
  leader_estimate_t estimate;
  tick_t tick;
};

std::string run_id_for(const Scenario& s);
run_info_t make_run_info(const Scenario& s, const RunOptions& opt, PerceptionMode perception);
run_summary_t make_summary(const Scenario& s, const RunStats& st, int64_t utime);
// Robot id's camera `cam` image at this stop, every field but its pixels (data left empty: the
// outbox encodes straight from the engine's image).
image_t image_header(const Engine& e, int id, int cam);
void fill_rays(const std::vector<Eigen::Vector3d>& rays, Engine& e, int id, led_rays_t* m);
// Publishes the sensors of one due robot; returns its depth reading. With images_sent, its
// camera images went to its camera bus already (from the render thread): they are only logged.
double send_sensors(Engine& e, int id, Outbox& out, Scratch& sc, RunStats* st,
                    bool images_sent = false);
// "vision R3", "controller R0": a robot-side process by role and robot.
std::string proc_name(const char* role, int id);

// The progress line on stderr, every 2 s of wall time.
class Progress {
 public:
  Progress(bool on, double duration) : on_(on), duration_(duration), t0_(SteadyClock::now()) {}
  void update(double sim_t) {
    if (!on_) return;
    const double w = seconds_since(t0_);
    if (w < next_) return;
    next_ = w + 2.0;
    std::fprintf(stderr, "shoal-sim: t = %7.1f / %.0f s   %6.1fx real time\n", sim_t, duration_,
                 w > 0 ? sim_t / w : 0.0);
  }

 private:
  bool on_;
  double duration_;
  SteadyClock::time_point t0_;
  double next_ = 2.0;
};

}  // namespace shoal::sim
