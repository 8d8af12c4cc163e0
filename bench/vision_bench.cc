// Time per perception cycle on a pair of 256 x 192 images with one leader in view (issue 5 goal:
// under 0.3 ms on one core here), and the blob pass alone, hand-written versus OpenCV.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "shoal/frames.h"
#include "shoal/vision/vision.h"

namespace {

using shoal::BluebotModel;

// Two images with one leader 0.8 m away at bearing 30 deg, 10 deg below, drawn as 3 x 3 spots:
// upright (img, for the blob passes) and as the cameras deliver them, turned by 180 degrees (raw,
// for the vision).
struct Scene {
  BluebotModel model;
  std::vector<uint8_t> img[2], raw[2];
  Scene() {
    shoal::FisheyeLens lens(model.lens);
    const int w = model.lens.width_px, h = model.lens.height_px;
    for (auto& im : img) im.assign(static_cast<size_t>(w * h), 0);
    const double b = shoal::deg2rad(30.0), p = shoal::deg2rad(10.0), yaw = shoal::deg2rad(60.0);
    const Eigen::Vector3d led1 =
        0.8 * Eigen::Vector3d(std::cos(p) * std::cos(b), std::cos(p) * std::sin(b), std::sin(p));
    for (const auto& off : model.leds_m) {
      const Eigen::Vector3d pt = led1 + shoal::rot_z(yaw) * off;
      for (int cam = 0; cam < 2; ++cam) {
        const Eigen::Matrix3d c2r = shoal::camera_to_robot(model.cameras[cam].azimuth_rad);
        double u, v;
        if (!lens.ray_to_pixel(c2r.transpose() * pt, &u, &v)) continue;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = static_cast<int>(std::lround(u)) + dx, y = static_cast<int>(std::lround(v)) + dy;
            if (x >= 0 && y >= 0 && x < w && y < h) img[cam][static_cast<size_t>(y * w + x)] = 200;
          }
      }
    }
    for (int cam = 0; cam < 2; ++cam) raw[cam].assign(img[cam].rbegin(), img[cam].rend());
  }
};

void BM_VisionProcessPair(benchmark::State& state) {
  Scene s;
  shoal::vision::Vision vision(s.model, shoal::vision::VisionParams{});
  int64_t tick = 0;
  for (auto _ : state) {
    const auto& e = vision.process(s.raw[0].data(), s.raw[1].data(), tick, tick);
    benchmark::DoNotOptimize(e.leaders.data());
    ++tick;
  }
  if (!vision.estimate().seen) state.SkipWithError("leader not seen");
}
BENCHMARK(BM_VisionProcessPair);

void BM_BlobsHandWritten(benchmark::State& state) {
  Scene s;
  shoal::vision::BlobDetector det(s.model.lens.width_px, s.model.lens.height_px, 32);
  for (auto _ : state) {
    benchmark::DoNotOptimize(det.detect(s.img[0].data(), 40, 1, 1500));
    benchmark::DoNotOptimize(det.detect(s.img[1].data(), 40, 1, 1500));
  }
}
BENCHMARK(BM_BlobsHandWritten);

// The same pass on the raw frames, read as their upright views in place (the vision's way).
void BM_BlobsHandWrittenTurned(benchmark::State& state) {
  Scene s;
  shoal::vision::BlobDetector det(s.model.lens.width_px, s.model.lens.height_px, 32);
  constexpr auto kTurned = shoal::vision::BlobDetector::Orientation::kTurned180;
  for (auto _ : state) {
    benchmark::DoNotOptimize(det.detect(s.raw[0].data(), 40, 1, 1500, kTurned));
    benchmark::DoNotOptimize(det.detect(s.raw[1].data(), 40, 1, 1500, kTurned));
  }
}
BENCHMARK(BM_BlobsHandWrittenTurned);

void BM_BlobsOpenCv(benchmark::State& state) {
  Scene s;
  shoal::vision::OpenCvBlobDetector det(s.model.lens.width_px, s.model.lens.height_px);
  std::vector<shoal::vision::Blob> out;
  out.reserve(64);
  for (auto _ : state) {
    benchmark::DoNotOptimize(det.detect(s.img[0].data(), 40, 1, 1500, &out));
    benchmark::DoNotOptimize(det.detect(s.img[1].data(), 40, 1, 1500, &out));
  }
}
BENCHMARK(BM_BlobsOpenCv);

}  // namespace
