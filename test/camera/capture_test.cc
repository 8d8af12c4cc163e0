// CameraPair: each cycle takes the right camera's frame, then the left's, and makes them the
// image_t messages shoal-sim publishes (the fields the vision checks), stamped alike with the
// cycle's capture time and tick -1; the end of a sequence and a camera that stops are named.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fake_source.h"
#include "shoal/camera/capture.h"
#include "shoal/lens.h"
#include "shoal/vision/cycle.h"

namespace shoal::camera {
namespace {

using test::FakeSource;

CaptureOptions options(int robot_id, int64_t* clock_us) {
  CaptureOptions opt;
  opt.robot_id = robot_id;
  opt.now_us = [clock_us] { return *clock_us += 1000; };  // each call 1 ms later
  return opt;
}

TEST(CameraPair, ImagesCarryTheFieldsTheVisionChecks) {
  FakeSource left("l_%d.png", test::grey_frames(2, 10));
  FakeSource right("r_%d.png", test::grey_frames(2, 20));
  int64_t clock = 7000000;
  CameraPair pair(&left, &right, nullptr, options(3, &clock));
  ASSERT_EQ(pair.capture().status, CycleStatus::kCaptured);
  const LensParams lens;  // the facts sheet's 256 x 192
  for (Side s : {Side::kLeft, Side::kRight}) {
    const image_t& m = pair.image(s);
    EXPECT_EQ(vision::check_image(m, lens, 3), vision::ImageError::kNone);
    EXPECT_EQ(m.camera, s == Side::kLeft ? image_t::CAMERA_LEFT : image_t::CAMERA_RIGHT);
    EXPECT_EQ(m.tick, -1);  // hardware frames
    EXPECT_EQ(m.robot_id, 3);
    EXPECT_EQ(m.width, 256);
    EXPECT_EQ(m.height, 192);
    EXPECT_EQ(m.pixel_format, image_t::FORMAT_GRAY8);
    EXPECT_EQ(m.size, 256 * 192);
    EXPECT_EQ(m.utime, 7001000);  // the clock read once, when the right frame was in
  }
  EXPECT_EQ(pair.image(Side::kLeft).data[0], 10);
  EXPECT_EQ(pair.image(Side::kRight).data[0], 20);
  ASSERT_EQ(pair.capture().status, CycleStatus::kCaptured);
  EXPECT_EQ(pair.image(Side::kLeft).utime, 7002000);
  EXPECT_EQ(pair.image(Side::kRight).utime, 7002000);
  EXPECT_EQ(pair.image(Side::kLeft).data[0], 11);
  EXPECT_EQ(pair.cycles(), 2u);
}

TEST(CameraPair, TheRightCameraIsReadBeforeTheLeft) {
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("shoal-capture-" + std::to_string(::getpid()) + ".log")).string();
  std::filesystem::remove(log);
  FakeSource left("/dev/video1", test::grey_frames(2, 0), FakeSource::AtEnd::kEnd, log);
  FakeSource right("/dev/video0", test::grey_frames(2, 0), FakeSource::AtEnd::kEnd, log);
  int64_t clock = 0;
  CameraPair pair(&left, &right, nullptr, options(0, &clock));
  pair.capture();
  pair.capture();
  std::stringstream got;
  got << std::ifstream(log).rdbuf();
  std::filesystem::remove(log);
  EXPECT_EQ(got.str(),
            "read /dev/video0\nread /dev/video1\nread /dev/video0\nread /dev/video1\n");
}

TEST(CameraPair, TheEndOfASequenceIsNamedAndNothingOfItsCycleIsKept) {
  FakeSource left("left_%04d.png", test::grey_frames(1, 10));
  FakeSource right("right_%04d.png", test::grey_frames(2, 20));
  int64_t clock = 0;
  CameraPair pair(&left, &right, nullptr, options(1, &clock));
  ASSERT_EQ(pair.capture().status, CycleStatus::kCaptured);
  const CycleOutcome end = pair.capture();
  EXPECT_EQ(end.status, CycleStatus::kEnded);
  EXPECT_EQ(end.side, Side::kLeft);
  EXPECT_NE(end.message.find("left camera left_%04d.png"), std::string::npos) << end.message;
  EXPECT_NE(end.message.find("ended after 1 frames"), std::string::npos) << end.message;
  EXPECT_EQ(pair.cycles(), 1u);
}

TEST(CameraPair, ACameraThatStopsDeliveringIsNamed) {
  FakeSource left("/dev/video1", test::grey_frames(5, 0));
  FakeSource right("/dev/video0", test::grey_frames(1, 0), FakeSource::AtEnd::kFail);
  int64_t clock = 0;
  CameraPair pair(&left, &right, nullptr, options(1, &clock));
  ASSERT_EQ(pair.capture().status, CycleStatus::kCaptured);
  const CycleOutcome out = pair.capture();
  EXPECT_EQ(out.status, CycleStatus::kFailed);
  EXPECT_EQ(out.side, Side::kRight);
  EXPECT_EQ(out.message, "right camera /dev/video0 stopped delivering frames after 1 frames");
}

TEST(CameraPair, WithLoopASequenceStartsAgainAtItsEnd) {
  FakeSource left("l_%d.png", test::grey_frames(2, 10));
  FakeSource right("r_%d.png", test::grey_frames(3, 20));
  int64_t clock = 0;
  CaptureOptions opt = options(1, &clock);
  opt.loop = true;
  CameraPair pair(&left, &right, nullptr, opt);
  const int want_left[] = {10, 11, 10, 11, 10, 11, 10};
  const int want_right[] = {20, 21, 22, 20, 21, 22, 20};
  for (int i = 0; i < 7; ++i) {
    ASSERT_EQ(pair.capture().status, CycleStatus::kCaptured) << i;
    EXPECT_EQ(pair.image(Side::kLeft).data[0], want_left[i]) << i;
    EXPECT_EQ(pair.image(Side::kRight).data[0], want_right[i]) << i;
  }
}

TEST(CameraPair, ColourFramesOfAnotherSizeArriveAsTheLensModelsGrey) {
  std::vector<cv::Mat> colour(1, cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 10, 250)));
  FakeSource left("l.mp4", colour);
  FakeSource right("r.mp4", colour);
  int64_t clock = 0;
  CameraPair pair(&left, &right, nullptr, options(2, &clock));
  ASSERT_EQ(pair.capture().status, CycleStatus::kCaptured);
  EXPECT_TRUE(pair.resized(Side::kLeft));
  for (uint8_t v : pair.image(Side::kLeft).data) ASSERT_EQ(v, 90);
  EXPECT_EQ(vision::check_image(pair.image(Side::kRight), LensParams{}, 2),
            vision::ImageError::kNone);
}

TEST(OpenCameras, TheSameDeviceForBothSidesNeedsASwitch) {
  EXPECT_THROW(open_cameras(parse_source("/dev/video0"), parse_source("0"), false, 256, 192),
               CameraError);
}

TEST(OpenCameras, AnErrorNamesTheSideAndTheSource) {
  try {
    open_cameras(parse_source("/dev/video98"), parse_source("/dev/video99"), false, 256, 192);
    FAIL() << "opened";
  } catch (const CameraError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("left camera: ", 0), 0u) << m;
    EXPECT_NE(m.find("/dev/video98"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace shoal::camera
