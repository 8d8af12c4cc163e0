// The blob pass on a camera's raw frame (turned by 180 degrees, lcmtypes/shoal_image_t.lcm), read
// as its upright view in place: the very blobs, bit for bit, that the frame turned upright gives,
// kept, cut and dropped alike. The vision's estimates rest on it.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "shoal/scenario.h"
#include "shoal/vision/blobs.h"
#include "synth.h"

namespace shoal::vision {
namespace {

constexpr int kW = 256, kH = 192, kMaxBlobs = 8;
constexpr auto kTurned = BlobDetector::Orientation::kTurned180;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Both passes' kept and dropped blobs, field by field.
void expect_same(const BlobDetector& up, int n_up, const BlobDetector& raw, int n_raw) {
  ASSERT_EQ(n_up, n_raw);
  EXPECT_EQ(up.overflow(), raw.overflow());
  for (int i = 0; i < n_up; ++i) {
    const Blob &a = up.blobs()[i], &b = raw.blobs()[i];
    EXPECT_TRUE(same_bits(a.u_px, b.u_px) && same_bits(a.v_px, b.v_px)) << "blob " << i;
    EXPECT_TRUE(same_bits(a.cov_uu, b.cov_uu) && same_bits(a.cov_uv, b.cov_uv) &&
                same_bits(a.cov_vv, b.cov_vv))
        << "blob " << i;
    EXPECT_EQ(a.pixels, b.pixels);
    EXPECT_EQ(a.split, b.split);
  }
  ASSERT_EQ(up.num_dropped(), raw.num_dropped());
  for (int i = 0; i < up.num_dropped(); ++i) {
    const DroppedBlob &a = up.dropped()[i], &b = raw.dropped()[i];
    EXPECT_TRUE(same_bits(a.u_px, b.u_px) && same_bits(a.v_px, b.v_px)) << "dropped " << i;
    EXPECT_EQ(a.pixels, b.pixels);
    EXPECT_EQ(a.why, b.why);
  }
}

TEST(BlobDetector, ARawFrameGivesTheBlobsOfItsUprightView) {
  const BluebotModel model;
  ASSERT_EQ(model.lens.width_px, kW);
  ASSERT_EQ(model.lens.height_px, kH);
  Rng rng(11);
  int kept = 0, split = 0, dropped = 0;
  for (int image = 0; image < 40; ++image) {
    test::Synth synth(model);  // draws raw frames; the upright view is their reverse
    // Spots of all sizes anywhere (edges and corners included), some stacked close enough for
    // their halos to touch (cut at the valley), a few too big, and more than kMaxBlobs at times.
    const int spots = 2 + image % 12;
    for (int k = 0; k < spots; ++k) {
      const double u = rng.uniform(-2.0, kW + 1.0), v = rng.uniform(-2.0, kH + 1.0);
      const double r = k % 7 == 6 ? rng.uniform(22.0, 30.0) : rng.uniform(0.6, 3.0);
      synth.draw_aa_disc(0, u, v, r, rng.uniform(60.0, 255.0));
      if (k % 2 == 0) {
        synth.draw_aa_disc(0, u + rng.uniform(-0.5, 0.5), v + 2.0 * r + 0.5, r, 200.0);
      }
    }
    const std::vector<uint8_t> raw(synth.left(), synth.left() + kW * kH);
    const std::vector<uint8_t> upright(raw.rbegin(), raw.rend());
    BlobDetector a(kW, kH, kMaxBlobs), b(kW, kH, kMaxBlobs);
    for (int threshold : {40, 130}) {  // the word scan, and the pixel by pixel scan above 127
      const int n_up = a.detect(upright.data(), threshold, 2, 1500);
      const int n_raw = b.detect(raw.data(), threshold, 2, 1500, kTurned);
      expect_same(a, n_up, b, n_raw);
      kept += n_up;
      dropped += a.num_dropped();
      for (int i = 0; i < n_up; ++i) split += a.blobs()[i].split;
    }
  }
  // The cases were all there.
  EXPECT_GT(kept, 200);
  EXPECT_GT(split, 50);
  EXPECT_GT(dropped, 20);
  std::printf("%d blobs kept (%d cut from a larger one), %d dropped: the same bits\n", kept, split,
              dropped);
}

// Centroids are the upright view's pixels: a spot at raw (row 20, col 30) is upright pixel
// (u, v) = (kW - 31, kH - 21).
TEST(BlobDetector, CentroidsOfARawFrameAreUprightPixels) {
  std::vector<uint8_t> raw(kW * kH, 0);
  for (int row = 19; row <= 21; ++row) {
    for (int col = 29; col <= 31; ++col) raw[static_cast<size_t>(row * kW + col)] = 150;
  }
  BlobDetector det(kW, kH, kMaxBlobs);
  ASSERT_EQ(det.detect(raw.data(), 40, 1, 1500, kTurned), 1);
  EXPECT_NEAR(det.blobs()[0].u_px, kW - 31, 1e-12);
  EXPECT_NEAR(det.blobs()[0].v_px, kH - 21, 1e-12);
  ASSERT_EQ(det.detect(raw.data(), 40, 1, 1500), 1);  // read as it lies
  EXPECT_NEAR(det.blobs()[0].u_px, 30, 1e-12);
  EXPECT_NEAR(det.blobs()[0].v_px, 20, 1e-12);
}

}  // namespace
}  // namespace shoal::vision
