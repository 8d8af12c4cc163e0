// SwitchCommand and the capture cycle with a switch: `CMD right` before the right camera's
// frame, `CMD left` before the left's, every cycle, waited for; a failing command is an error
// naming it. The command is a script that records its argument (record_switch.sh).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fake_source.h"
#include "shoal/camera/capture.h"
#include "shoal/camera/switch_command.h"

namespace shoal::camera {
namespace {

class SwitchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    log_ = (std::filesystem::temp_directory_path() /
            ("shoal-switch-" + std::to_string(::getpid()) + ".log"))
               .string();
    std::filesystem::remove(log_);
  }
  void TearDown() override { std::filesystem::remove(log_); }
  std::string recorder() const {
    return "sh " SHOAL_SOURCE_DIR "/test/camera/record_switch.sh " + log_;
  }
  std::string recorded() const {
    std::ifstream f(log_);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  std::string log_;
};

TEST_F(SwitchTest, TheCommandGetsTheSideAsItsLastArgument) {
  const SwitchCommand sw(recorder());
  sw.select(Side::kLeft);
  sw.select(Side::kRight);
  EXPECT_EQ(recorded(), "left\nright\n");
}

TEST_F(SwitchTest, EachCycleSwitchesToTheRightThenTheLeftBeforeEachCapture) {
  const SwitchCommand sw(recorder());
  // One device behind the adapter: both sides read the same source.
  test::FakeSource device("/dev/video0", test::grey_frames(4, 1), test::FakeSource::AtEnd::kEnd,
                          log_);
  CaptureOptions opt;
  opt.now_us = [] { return int64_t{5}; };
  CameraPair pair(&device, &device, &sw, opt);
  ASSERT_EQ(pair.capture().status, CycleStatus::kCaptured);
  ASSERT_EQ(pair.capture().status, CycleStatus::kCaptured);
  EXPECT_EQ(recorded(),
            "right\nread /dev/video0\nleft\nread /dev/video0\n"
            "right\nread /dev/video0\nleft\nread /dev/video0\n");
  // Frames alternate between the sides as the adapter switches: right got 1 and 3, left 2 and 4.
  EXPECT_EQ(pair.image(Side::kRight).data[0], 3);
  EXPECT_EQ(pair.image(Side::kLeft).data[0], 4);
}

TEST_F(SwitchTest, ANonZeroExitIsAnErrorNamingTheCommandAndStatus) {
  const SwitchCommand sw("exit 3; true");
  try {
    sw.select(Side::kRight);
    FAIL() << "no error";
  } catch (const CameraError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'exit 3; true right'"), std::string::npos) << m;
    EXPECT_NE(m.find("exit status 3"), std::string::npos) << m;
  }
  // A command that is not there: the shell's 127.
  EXPECT_THROW(SwitchCommand("/nonexistent/switch-cams").select(Side::kLeft), CameraError);
}

TEST_F(SwitchTest, AFailingSwitchStopsTheCycleNamingTheCamera) {
  const SwitchCommand sw("false");  // fails for every side
  test::FakeSource right("/dev/video0", test::grey_frames(1, 1));
  test::FakeSource left("/dev/video1", test::grey_frames(1, 1));
  CaptureOptions opt;
  opt.now_us = [] { return int64_t{0}; };
  CameraPair pair(&left, &right, &sw, opt);
  try {
    pair.capture();
    FAIL() << "no error";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("right camera /dev/video0"), std::string::npos)
        << e.what();
  }
}

TEST_F(SwitchTest, ASwitchThatHangsIsKilledAtItsTimeout) {
  const SwitchCommand sw("sleep 30; true", 0.3);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(sw.select(Side::kLeft), CameraError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

}  // namespace
}  // namespace shoal::camera
