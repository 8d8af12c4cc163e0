// After warm-up, a perception cycle allocates nothing: a global operator new counter in this test
// executable watches Vision::process and process_rays.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "shoal/frames.h"
#include "shoal/vision/vision.h"
#include "synth.h"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace shoal::vision {
namespace {

TEST(VisionAllocation, ProcessAllocatesNothingAfterWarmUp) {
  const BluebotModel model;
  Vision vision(model, VisionParams{});
  test::Synth a(model), b(model);
  a.draw_leader(test::RelPose{0.6, deg2rad(40.0), deg2rad(10.0), deg2rad(100.0)});
  a.draw_leader(test::RelPose{1.1, deg2rad(-70.0), deg2rad(-5.0), deg2rad(-20.0)});
  b.draw_disc(1, 60.0, 60.0, 30.0, 255);  // glare: a blob the blob pass drops (blob record)
  Eigen::Vector3d rays[3];
  const auto pts = test::led_points(model, test::RelPose{0.9, 1.0, 0.1, 0.4});
  for (int i = 0; i < 3; ++i) rays[i] = pts[i].normalized();
  vision.process(a.left(), a.right(), 0, 0);
  const long before = g_allocations.load();
  for (int k = 0; k < 20; ++k) {
    vision.process(a.left(), a.right(), k, k);
    vision.process(b.left(), b.right(), k, k);
    vision.process(a.left(), nullptr, k, k);
    vision.process_rays(rays, 3, k, k);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(vision.process(a.left(), a.right(), 0, 0).seen);
}

}  // namespace
}  // namespace shoal::vision
