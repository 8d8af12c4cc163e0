// Controller step cost: a follower seeing one or three leaders, and an open-loop leader.
#include <benchmark/benchmark.h>

#include <cmath>

#include "shoal/controller/controller.h"
#include "shoal/frames.h"

namespace {

using shoal::controller::Controller;
using shoal::controller::ControllerInputs;
using shoal::controller::ControllerParams;

shoal::LeaderObservation observation(double x, double y, double heading) {
  shoal::LeaderObservation o;
  o.position_m = Eigen::Vector3d(x, y, 0.05);
  o.bearing_rad = shoal::bearing_of(o.position_m);
  o.pitch_rad = shoal::pitch_of(o.position_m);
  o.distance_m = o.position_m.norm();
  o.heading_rad = heading;
  o.distance_valid = o.heading_valid = true;
  return o;
}

void BM_FollowerStep(benchmark::State& state) {
  const shoal::BluebotModel robot;
  ControllerParams p;
  p.role = shoal::Role::kFollower;
  Controller c(p, robot);
  shoal::LeaderEstimate e;
  e.seen = true;
  for (int i = 0; i < state.range(0); ++i) e.leaders.push_back(observation(0.5 + i, 0.1 * i, 0.2));
  ControllerInputs in;
  in.estimate = &e;
  in.has_depth = true;
  in.depth_m = 0.3;
  for (int k = 0; k < 100; ++k) c.step(in);  // warm up
  int64_t k = 0;
  for (auto _ : state) {
    in.utime = e.utime = 200000 * ++k;
    e.leaders[0].heading_rad = 0.2 + 0.01 * std::sin(0.1 * static_cast<double>(k));
    benchmark::DoNotOptimize(c.step(in));
  }
}
BENCHMARK(BM_FollowerStep)->Arg(1)->Arg(3);

void BM_LeaderStep(benchmark::State& state) {
  const shoal::BluebotModel robot;
  ControllerParams p;
  p.role = shoal::Role::kLeader;
  p.leader.depth_m = 0.3;
  Controller c(p, robot);
  ControllerInputs in;
  in.has_depth = true;
  int64_t k = 0;
  for (auto _ : state) {
    in.utime = 200000 * ++k;
    in.depth_m = 0.3 + 0.02 * std::sin(0.1 * static_cast<double>(k));
    benchmark::DoNotOptimize(c.step(in));
  }
}
BENCHMARK(BM_LeaderStep);

}  // namespace
