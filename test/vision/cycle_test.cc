// Between the bus and the vision core: reading an encoded image where it lies, checking it, and
// pairing the two cameras of a cycle.
#include <gtest/gtest.h>

#include <vector>

#include "shoal/lens.h"
#include "shoal/vision/cycle.h"

namespace shoal::vision {
namespace {

image_t make_image(int robot, int cam, int64_t tick, int w = 256, int h = 192) {
  image_t m{};
  m.utime = 123456789012;
  m.tick = tick;
  m.robot_id = robot;
  m.camera = static_cast<int8_t>(cam);
  m.width = static_cast<int16_t>(w);
  m.height = static_cast<int16_t>(h);
  m.pixel_format = image_t::FORMAT_GRAY8;
  m.size = w * h;
  m.data.resize(static_cast<size_t>(m.size));
  for (size_t i = 0; i < m.data.size(); ++i) m.data[i] = static_cast<uint8_t>(i * 31 + 7);
  return m;
}

std::vector<uint8_t> encode(const image_t& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

LensParams lens() {
  LensParams l;
  l.width_px = 256;
  l.height_px = 192;
  return l;
}

TEST(ReadImage, ReadsWhatLcmsEncoderWroteWithoutCopyingThePixels) {
  const image_t m = make_image(3, 1, -42);
  const std::vector<uint8_t> b = encode(m);
  ImageView v;
  ASSERT_TRUE(read_image(b.data(), static_cast<int>(b.size()), &v));
  EXPECT_EQ(v.header.utime, m.utime);
  EXPECT_EQ(v.header.tick, -42);
  EXPECT_EQ(v.header.robot_id, 3);
  EXPECT_EQ(v.header.camera, 1);
  EXPECT_EQ(v.header.width, 256);
  EXPECT_EQ(v.header.height, 192);
  EXPECT_EQ(v.header.pixel_format, image_t::FORMAT_GRAY8);
  EXPECT_EQ(v.header.size, 256 * 192);
  EXPECT_TRUE(v.header.data.empty());
  // The pixels are the message's own bytes, at the end of it.
  EXPECT_EQ(v.pixels, b.data() + b.size() - m.data.size());
  EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), v.pixels));
  EXPECT_EQ(check_image(v, lens(), 3), ImageError::kNone);
  EXPECT_EQ(check_image(v, lens(), 4), ImageError::kRobot);
}

TEST(ReadImage, RefusesWhatIsNotOneWholeImage) {
  std::vector<uint8_t> b = encode(make_image(1, 0, 5));
  ImageView v;
  EXPECT_FALSE(read_image(b.data(), static_cast<int>(b.size()) - 1, &v));  // truncated
  EXPECT_FALSE(read_image(b.data(), 20, &v));                              // header cut
  std::vector<uint8_t> longer = b;
  longer.push_back(0);
  EXPECT_FALSE(read_image(longer.data(), static_cast<int>(longer.size()), &v));  // trailing byte
  std::vector<uint8_t> other = b;
  other[0] ^= 0x40;  // another type's hash
  EXPECT_FALSE(read_image(other.data(), static_cast<int>(other.size()), &v));
  std::vector<uint8_t> negative = b;
  negative[34] = 0xff;  // size < 0
  EXPECT_FALSE(read_image(negative.data(), static_cast<int>(negative.size()), &v));
}

TEST(ReadImage, ChecksAViewAsItChecksADecodedImage) {
  // Same verdicts on the same bytes, decoded by LCM or read in place.
  std::vector<image_t> cases = {make_image(2, 0, 1), make_image(2, 1, 1, 128, 96),
                                make_image(2, 0, 1), make_image(2, 5, 1), make_image(9, 0, 1)};
  cases[2].pixel_format = 7;
  const std::vector<ImageError> want = {ImageError::kNone, ImageError::kSize, ImageError::kFormat,
                                        ImageError::kCamera, ImageError::kRobot};
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::vector<uint8_t> b = encode(cases[i]);
    image_t decoded;
    ASSERT_EQ(decoded.decode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
    ImageView v;
    ASSERT_TRUE(read_image(b.data(), static_cast<int>(b.size()), &v));
    EXPECT_EQ(check_image(decoded, lens(), 2), want[i]) << i;
    EXPECT_EQ(check_image(v, lens(), 2), want[i]) << i;
  }
}

TEST(CyclePairer, PairsTheCamerasOfATickAndReleasesAHalfCycleOnTheTick) {
  std::vector<Cycle> got;
  CyclePairer p(4, 100000, [&](const Cycle& c) { got.push_back(c); });
  const uint8_t left[4] = {1, 1, 1, 1}, right[4] = {2, 2, 2, 2};
  p.add(0, 1000, 7, left);
  EXPECT_TRUE(p.pending());
  p.add(1, 1000, 7, right);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].tick, 7);
  EXPECT_EQ(got[0].left[0], 1);
  EXPECT_EQ(got[0].right, right);  // the image that completes a cycle is not copied
  EXPECT_FALSE(p.pending());
  p.add(1, 2000, 8, right);  // its partner never comes
  p.flush_through_tick(7);
  EXPECT_EQ(got.size(), 1u);
  p.flush_through_tick(8);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].left, nullptr);
  EXPECT_EQ(got[1].right[0], 2);
  p.add(0, 5000, 9, left);
  p.add(1, 4000, 6, right);  // older than the pending one: dropped
  EXPECT_EQ(p.stats().stale, 1u);
  EXPECT_EQ(p.stats().complete, 1u);
  EXPECT_EQ(p.stats().incomplete, 1u);
}

TEST(CyclePairer, PairsHardwareFramesByTimeWithinTheWindow) {
  std::vector<Cycle> got;
  CyclePairer p(4, 100000, [&](const Cycle& c) { got.push_back(c); });
  const uint8_t img[4] = {};
  p.add(0, 1000000, -1, img);
  p.add(1, 1090000, -1, img);  // 90 ms apart: one cycle
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].utime, 1000000);
  p.add(0, 2000000, -1, img);
  p.add(1, 2200000, -1, img);  // 200 ms apart: the left one goes alone
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].right, nullptr);
  p.flush();
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[2].left, nullptr);
}

}  // namespace
}  // namespace shoal::vision
