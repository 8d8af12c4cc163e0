// FrameConverter: what the vision takes from a captured frame. The expected pixels are written
// down from the rules (blue is OpenCV's channel 0; a 2:1 area resize averages 2 x 2 blocks), not
// taken from the converter.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>

#include "shoal/camera/convert.h"
#include "shoal/camera/source.h"

namespace shoal::camera {
namespace {

constexpr int kW = 256, kH = 192;

TEST(FrameConverter, AColourFrameGivesItsBlueChannel) {
  cv::Mat bgr(kH, kW, CV_8UC3);
  for (int r = 0; r < kH; ++r) {
    for (int c = 0; c < kW; ++c) {
      bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uint8_t>((r + c) % 256), 200, 17);
    }
  }
  FrameConverter conv(kW, kH);
  std::vector<uint8_t> out(kW * kH, 0);
  conv.convert(bgr, out.data());
  EXPECT_FALSE(conv.resized());
  for (int r = 0; r < kH; ++r) {
    for (int c = 0; c < kW; ++c) ASSERT_EQ(out[r * kW + c], (r + c) % 256) << r << "," << c;
  }
}

TEST(FrameConverter, AFrameWithAlphaGivesItsBlueChannelToo) {
  const cv::Mat bgra(kH, kW, CV_8UC4, cv::Scalar(42, 1, 2, 255));
  FrameConverter conv(kW, kH);
  std::vector<uint8_t> out(kW * kH, 0);
  conv.convert(bgra, out.data());
  for (uint8_t v : out) ASSERT_EQ(v, 42);
}

TEST(FrameConverter, AGreyFrameOfTheLensSizePassesBitForBitInItsOwnOrientation) {
  cv::Mat grey(kH, kW, CV_8UC1);
  cv::randu(grey, 0, 256);
  grey.at<uint8_t>(0, 0) = 250;  // a corner marks the orientation: nothing flipped or turned
  grey.at<uint8_t>(kH - 1, kW - 1) = 3;
  FrameConverter conv(kW, kH);
  std::vector<uint8_t> out(kW * kH, 0);
  conv.convert(grey, out.data());
  EXPECT_EQ(out[0], 250);
  EXPECT_EQ(out[kW * kH - 1], 3);
  EXPECT_EQ(0, std::memcmp(out.data(), grey.data, out.size()));
}

TEST(FrameConverter, ALargerFrameIsResizedByAveragingItsPixels) {
  // 512 x 384: every 2 x 2 block holds 10, 20, 30, 40, whose mean is 25; one block at the top
  // left holds 100 everywhere, which stays there (no flip).
  cv::Mat big(2 * kH, 2 * kW, CV_8UC3);
  for (int r = 0; r < 2 * kH; ++r) {
    for (int c = 0; c < 2 * kW; ++c) {
      const uint8_t v = static_cast<uint8_t>(10 + 10 * ((r % 2) * 2 + (c % 2)));
      big.at<cv::Vec3b>(r, c) = cv::Vec3b(v, 255, 255);
    }
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) big.at<cv::Vec3b>(r, c) = cv::Vec3b(100, 0, 0);
  }
  FrameConverter conv(kW, kH);
  std::vector<uint8_t> out(kW * kH, 0);
  conv.convert(big, out.data());
  EXPECT_TRUE(conv.resized());
  EXPECT_EQ(out[0], 100);
  for (size_t i = 1; i < out.size(); ++i) ASSERT_EQ(out[i], 25) << i;
}

TEST(FrameConverter, ASmallerFrameIsScaledUpToTheLensSize) {
  const cv::Mat small(96, 128, CV_8UC1, cv::Scalar(77));
  FrameConverter conv(kW, kH);
  std::vector<uint8_t> out(kW * kH, 0);
  conv.convert(small, out.data());
  EXPECT_TRUE(conv.resized());
  for (uint8_t v : out) ASSERT_EQ(v, 77);
}

TEST(FrameConverter, FramesItCannotTakeAreRefusedByName) {
  FrameConverter conv(kW, kH);
  std::vector<uint8_t> out(kW * kH, 0);
  EXPECT_THROW(conv.convert(cv::Mat(kH, kW, CV_16UC1, cv::Scalar(0)), out.data()), CameraError);
  EXPECT_THROW(conv.convert(cv::Mat(kH, kW, CV_8UC2, cv::Scalar(0)), out.data()), CameraError);
  EXPECT_THROW(conv.convert(cv::Mat(), out.data()), CameraError);
  EXPECT_THROW(FrameConverter(0, kH), CameraError);
}

}  // namespace
}  // namespace shoal::camera
