// The sources on files and devices: image sequences read frame by frame to their end, video
// files, and clear errors (naming the source) for what cannot be read. No camera is needed: a
// missing device and /dev/null stand for the failures a robot can have.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "shoal/camera/frame_source.h"

namespace shoal::camera {
namespace {

namespace fs = std::filesystem;

class FrameSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shoal-camera-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Frame i of a test sequence: grey, every pixel i * 10.
  void write_frame(const std::string& pattern, int i) {
    const cv::Mat img(192, 256, CV_8UC1, cv::Scalar(i * 10));
    ASSERT_TRUE(cv::imwrite(sequence_file(parse_source(path(pattern)), i), img));
  }
  void write_garbage(const std::string& name) {
    std::ofstream(path(name)) << "this is not an image";
  }
  fs::path dir_;
};

TEST_F(FrameSourceTest, ASequenceIsReadInOrderToItsFirstMissingIndex) {
  for (int i = 1; i <= 3; ++i) write_frame("left_%04d.png", i);  // starts at 1, as many do
  write_frame("left_%04d.png", 5);  // after the gap: not part of the sequence
  auto src = open_source(parse_source(path("left_%04d.png")), 256, 192);
  cv::Mat f;
  std::string why;
  for (int i = 1; i <= 3; ++i) {
    ASSERT_EQ(src->read(&f, &why), ReadStatus::kFrame);
    EXPECT_EQ(f.channels(), 1);
    EXPECT_EQ(f.at<uint8_t>(100, 100), i * 10);
  }
  EXPECT_EQ(src->read(&f, &why), ReadStatus::kEnd);
  EXPECT_EQ(src->frames(), 3);
  ASSERT_TRUE(src->rewind());
  ASSERT_EQ(src->read(&f, &why), ReadStatus::kFrame);
  EXPECT_EQ(f.at<uint8_t>(0, 0), 10);
}

TEST_F(FrameSourceTest, ASequenceWithoutItsFirstImageIsAnErrorNamingIt) {
  try {
    open_source(parse_source(path("none_%04d.png")), 256, 192);
    FAIL() << "opened";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("none_0000.png"), std::string::npos) << e.what();
  }
}

TEST_F(FrameSourceTest, AnUndecodableFirstImageIsAnErrorAtOpen) {
  write_garbage("bad_0000.png");
  try {
    open_source(parse_source(path("bad_%04d.png")), 256, 192);
    FAIL() << "opened";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot decode"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad_0000.png"), std::string::npos) << e.what();
  }
}

TEST_F(FrameSourceTest, AnUndecodableImageLaterStopsTheSequenceWithItsName) {
  write_frame("seq_%02d.png", 0);
  write_garbage("seq_01.png");
  auto src = open_source(parse_source(path("seq_%02d.png")), 256, 192);
  cv::Mat f;
  std::string why;
  ASSERT_EQ(src->read(&f, &why), ReadStatus::kFrame);
  ASSERT_EQ(src->read(&f, &why), ReadStatus::kFailed);
  EXPECT_NE(why.find("seq_01.png"), std::string::npos) << why;
}

TEST_F(FrameSourceTest, AVideoFileIsReadFrameByFrameToItsEnd) {
  // Motion JPEG in AVI: OpenCV writes and reads it without FFmpeg or GStreamer.
  const std::string file = path("left.avi");
  {
    cv::VideoWriter w(file, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                      5.0, cv::Size(320, 240), true);
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 4; ++i) w.write(cv::Mat(240, 320, CV_8UC3, cv::Scalar(200, 50, 50)));
  }
  auto src = open_source(parse_source(file), 256, 192);
  cv::Mat f;
  std::string why;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(src->read(&f, &why), ReadStatus::kFrame) << i;
    EXPECT_EQ(f.cols, 320);
    EXPECT_EQ(f.rows, 240);
    // JPEG is lossy, and OpenCV's own MJPEG codec rounds otherwise on aarch64 (181 there, 200
    // here): the channels stay apart, blue bright and red dark.
    EXPECT_GT(f.at<cv::Vec3b>(120, 160)[0], 150);
    EXPECT_LT(f.at<cv::Vec3b>(120, 160)[2], 100);
  }
  EXPECT_EQ(src->read(&f, &why), ReadStatus::kEnd);
  ASSERT_TRUE(src->rewind());
  EXPECT_EQ(src->read(&f, &why), ReadStatus::kFrame);
}

TEST_F(FrameSourceTest, AMissingOrUndecodableVideoFileIsAnErrorNamingIt) {
  EXPECT_THROW(open_source(parse_source(path("missing.mp4")), 256, 192), CameraError);
  write_garbage("garbage.mp4");
  try {
    open_source(parse_source(path("garbage.mp4")), 256, 192);
    FAIL() << "opened";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.mp4"), std::string::npos) << e.what();
  }
}

TEST_F(FrameSourceTest, AMissingDeviceIsAnErrorNamingIt) {
  try {
    open_source(parse_source("/dev/video99"), 256, 192);
    FAIL() << "opened";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/video99"), std::string::npos) << e.what();
  }
  try {
    open_source(parse_source("99"), 256, 192);
    FAIL() << "opened";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/video99"), std::string::npos) << e.what();
  }
}

TEST_F(FrameSourceTest, ADeviceThatIsNoCameraIsAnError) {
  EXPECT_THROW(open_source(parse_source("/dev/null"), 256, 192), CameraError);
  EXPECT_THROW(open_source(parse_source("/dev/"), 256, 192), CameraError);  // a directory
}

}  // namespace
}  // namespace shoal::camera
