// The physics step (forces, Bullet step or the free-flight fast path, surface and upright limits;
// `free_flight` is the fraction of steps on the fast path) for 1, 7 and 50 robots
// swimming under changing commands in the large cylinder, at the default step: each batch is
// 10 s of simulation (1000 steps at 10 ms).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "shoal/frames.h"
#include "shoal/scenario.h"
#include "shoal/sim/world.h"

namespace {

void BM_PhysicsStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const shoal::BluebotModel model = shoal::load_bluebot_file(SHOAL_SOURCE_DIR "/config/bluebot.yaml");
  const shoal::TankSpec tank{"cylinder", 0, 0, 6.4, 2.4};
  const shoal::sim::PhysicsParams params;
  std::vector<shoal::sim::RobotInit> robots;
  for (int i = 0; i < n; ++i) {  // a ring of robots 0.4 to 2.4 m out, heading round it
    const double a = 2.0 * shoal::kPi * i / n, r = 0.4 + 2.0 * (i % 5) / 4.0;
    robots.push_back({{r * std::cos(a), r * std::sin(a), 0.3 + 0.02 * (i % 7)}, a + shoal::kPi / 2});
  }
  shoal::Rng rng(7);
  int64_t steps = 0, free_steps = 0;
  for (auto _ : state) {
    // A fresh scene per batch, so every batch times the same 10 s: robots cruising, turning,
    // diving, some reaching the wall, not all piled up against it.
    state.PauseTiming();
    shoal::sim::World w(model, tank, params, 1, robots);
    auto command = [&] {
      for (int i = 0; i < n; ++i) {
        shoal::FinCommand c;
        c.hz = {rng.uniform(0, 3), rng.uniform(0, 10), rng.uniform(0, 10),
                rng.uniform() < 0.3 ? 6.0 : 0.0};
        w.set_command(i, c);
      }
    };
    command();
    w.advance(1.0);  // warm up: robots moving, contacts formed
    const int64_t free_before = w.free_flight_steps();
    state.ResumeTiming();
    for (int k = 0; k < 10; ++k) {
      command();
      w.advance(1.0);
    }
    steps += w.steps() - std::llround(1.0 / params.step_s);
    free_steps += w.free_flight_steps() - free_before;
    benchmark::DoNotOptimize(w.state_hash());
  }
  // CPU seconds per internal step (shown with an SI prefix, e.g. 25u = 25 microseconds).
  state.counters["per_step"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["free_flight"] = static_cast<double>(free_steps) / static_cast<double>(steps);
  state.SetItemsProcessed(steps * n);  // robot-steps
}
BENCHMARK(BM_PhysicsStep)->Arg(1)->Arg(7)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace
