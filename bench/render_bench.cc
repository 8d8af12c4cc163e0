// Camera images per second for the scene: 1 leader and 6 followers in a hexagon 0.5 m
// round it (the paper's section 5.2) in the large cylindrical tank, cycling over the robots; and
// for a swarm of n robots on rings round a leader (config/scenarios/swarm_50.yaml's slots), to
// see how the cost per image grows with the robots in view. Run
// with --benchmark_repetitions=9 and read the medians (image_ms: per image); LP_NUM_THREADS in
// the environment overrides the renderer's choice.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "shoal/frames.h"
#include "shoal/sim/render_farm.h"
#include "shoal/sim/renderer.h"

namespace shoal::sim {
namespace {

std::vector<RobotPose> hexagon_scene() {
  std::vector<RobotPose> s{{0, Eigen::Vector3d(0.6, -1.3, 0.3), 0.0, true}};
  for (int i = 0; i < 6; ++i) {
    const double a = deg2rad(60.0 * i);
    s.push_back({i + 1,
                 Eigen::Vector3d(0.6 + 0.5 * std::cos(a), -1.3 + 0.5 * std::sin(a), 0.3 + 0.02 * i),
                 a + 1.5, false});
  }
  return s;
}

// A leader and n - 1 followers on the rings of swarm_50.yaml (8 at 0.4 m, 16 at 0.8 m, 25 at
// 1.2 m, filled inner ring first), at depths 0.9 to 1.1 m, headings spread.
std::vector<RobotPose> swarm_scene(int n) {
  std::vector<RobotPose> s{{0, Eigen::Vector3d(0.6, -0.3, 1.0), 0.0, true}};
  const struct { double radius_m; int slots; double offset_deg; } rings[] = {
      {0.4, 8, 0.0}, {0.8, 16, 11.25}, {1.2, 25, 7.2}};
  for (const auto& ring : rings) {
    for (int k = 0; k < ring.slots && static_cast<int>(s.size()) < n; ++k) {
      const double a = deg2rad(ring.offset_deg + 360.0 * k / ring.slots);
      const int id = static_cast<int>(s.size());
      s.push_back({id,
                   Eigen::Vector3d(0.6 + ring.radius_m * std::cos(a),
                                   -0.3 + ring.radius_m * std::sin(a), 0.9 + 0.2 * (id % 5) / 4.0),
                   0.7 * id, false});
    }
  }
  return s;
}

// Each iteration renders one robot's images: both cameras (right, then left, as the sim asks
// for them), sharing the robot's cube, or one camera alone, which pays for the whole cube. The
// swarm moves between perception cycles; alone, it moves before every image so that no image
// reuses a cube. image_ms is wall time per image, gl_ms and compose_ms its two parts.
void run(benchmark::State& state, const RenderParams& p, bool both_cameras,
         std::vector<RobotPose> scene = hexagon_scene()) {
  const BluebotModel m = load_bluebot_file(SHOAL_SOURCE_DIR "/config/bluebot.yaml");
  Renderer r(m, TankSpec{}, p, 1);
  const int robots = static_cast<int>(scene.size());
  r.set_scene(scene);
  std::vector<uint8_t> img(static_cast<size_t>(r.width() * r.height()));
  // Warm up the shader variants.
  for (int k = 0; k < 2 * robots; ++k) r.render(k / 2, k % 2, img.data());
  const RenderStats before = r.stats();
  const auto start = std::chrono::steady_clock::now();
  int k = 0;
  for (auto _ : state) {
    const int robot = k % robots;
    if (!both_cameras || robot == 0) {
      for (RobotPose& rp : scene) rp.position_m.x() += 1e-4;
      r.set_scene(scene);
    }
    if (both_cameras) {
      r.render(robot, 1, img.data());
      benchmark::DoNotOptimize(img.data());
      r.render(robot, 0, img.data());
    } else {
      r.render(robot, k / robots % 2, img.data());
    }
    benchmark::DoNotOptimize(img.data());
    ++k;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const RenderStats& s = r.stats();
  const double n = static_cast<double>(s.images - before.images);
  state.counters["image_ms"] = 1e3 * wall_s / n;
  state.counters["gl_ms"] = 1e3 * (s.gl_s - before.gl_s) / n;
  state.counters["compose_ms"] = 1e3 * (s.compose_s - before.compose_s) / n;
  state.SetItemsProcessed(static_cast<int64_t>(n));
}

void BM_RenderOneCamera(benchmark::State& state) {
  RenderParams p;
  p.face_px = static_cast<int>(state.range(0));
  run(state, p, /*both_cameras=*/false);
}
BENCHMARK(BM_RenderOneCamera)->Arg(64)->Arg(96)->Arg(128)->Unit(benchmark::kMicrosecond);

void BM_RenderBothCameras(benchmark::State& state) {
  RenderParams p;
  p.face_px = static_cast<int>(state.range(0));
  run(state, p, /*both_cameras=*/true);
}
BENCHMARK(BM_RenderBothCameras)->Arg(64)->Arg(96)->Arg(128)->Unit(benchmark::kMicrosecond);

void BM_RenderBothCamerasWithNoiseAndLamps(benchmark::State& state) {
  RenderParams p;
  p.noise_std = 2.0;
  p.lamps.push_back({Eigen::Vector3d(0.0, 0.0, -1.5), 0.15, 600.0});
  p.lamps.push_back({Eigen::Vector3d(1.5, -1.0, -1.5), 0.15, 600.0});
  run(state, p, /*both_cameras=*/true);
}
BENCHMARK(BM_RenderBothCamerasWithNoiseAndLamps)->Unit(benchmark::kMicrosecond);

// Both cameras of each robot of a swarm of range(0) robots in turn, range(1) = 0 with the
// renderer's culling off (every hull drawn into every face).
void BM_RenderSwarm(benchmark::State& state) {
  RenderParams p;
  p.cull = state.range(1) != 0;
  run(state, p, /*both_cameras=*/true, swarm_scene(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_RenderSwarm)
    ->Args({7, 1})->Args({25, 1})->Args({50, 1})->Args({50, 0})
    ->Unit(benchmark::kMicrosecond);

// The engine's way: every follower of a swarm of range(0) robots at one stop, both cameras, on
// a RenderFarm of range(1) threads. image_ms is wall time per image.
void BM_RenderFarmSwarm(benchmark::State& state) {
  const BluebotModel m = load_bluebot_file(SHOAL_SOURCE_DIR "/config/bluebot.yaml");
  RenderParams p;
  p.threads = static_cast<int>(state.range(1));
  RenderFarm farm(m, TankSpec{}, p, 1);
  std::vector<RobotPose> scene = swarm_scene(static_cast<int>(state.range(0)));
  std::vector<int> followers;
  std::vector<std::vector<uint8_t>> images;
  std::vector<uint8_t*> out;
  for (size_t i = 1; i < scene.size(); ++i) followers.push_back(scene[i].id);
  images.resize(2 * followers.size());
  for (auto& img : images) {
    img.assign(static_cast<size_t>(farm.width() * farm.height()), 0);
    out.push_back(img.data());
  }
  farm.set_scene(scene);
  farm.render(followers, out.data());  // warm up every thread's renderer
  const auto start = std::chrono::steady_clock::now();
  uint64_t images_done = 0;
  for (auto _ : state) {
    for (RobotPose& rp : scene) rp.position_m.x() += 1e-4;
    farm.set_scene(scene);
    farm.render(followers, out.data());
    benchmark::DoNotOptimize(out.data());
    images_done += 2 * followers.size();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state.counters["image_ms"] = 1e3 * wall_s / static_cast<double>(images_done);
  state.SetItemsProcessed(static_cast<int64_t>(images_done));
}
BENCHMARK(BM_RenderFarmSwarm)
    ->Args({7, 1})->Args({7, 2})->Args({50, 1})->Args({50, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace shoal::sim
