// load_camera_config: the image size and the default period come from the robot model, or from a
// scenario (its model and its perception period), as they do for shoal-vision.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "shoal/camera/config.h"
#include "shoal/config.h"

namespace shoal::camera {
namespace {

const std::string kSrc = SHOAL_SOURCE_DIR;

TEST(CameraConfig, WithoutAScenarioTheRobotModelGivesSizeAndPeriod) {
  // exe_dir such that exe_dir/../../config/bluebot.yaml is the source tree's.
  const CameraConfig c = load_camera_config("", "", {}, 1, kSrc + "/src/camera");
  EXPECT_EQ(c.lens.width_px, 256);  // config/bluebot.yaml: facts, 256 x 192
  EXPECT_EQ(c.lens.height_px, 192);
  EXPECT_DOUBLE_EQ(c.period_s, 0.2);  // facts: 5 Hz on the robots
}

TEST(CameraConfig, AScenarioGivesItsPerceptionPeriodAndChecksTheRobot) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("shoal-camcfg-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/slow.yaml";
  {
    std::ifstream in(kSrc + "/config/scenarios/4_1_side_by_side.yaml");
    std::ofstream out(file);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("perception:", 0) == 0) line = "perception: {mode: rendered, period_s: 0.5}";
      if (line.rfind("robot_model:", 0) == 0) {
        line = "robot_model: " + kSrc + "/config/bluebot.yaml";
      }
      out << line << "\n";
    }
  }
  const CameraConfig c = load_camera_config(file, "", {}, 1, "/nonexistent");
  EXPECT_DOUBLE_EQ(c.period_s, 0.5);
  EXPECT_EQ(c.lens.width_px, 256);
  EXPECT_THROW(load_camera_config(file, "", {}, 7, "/nonexistent"), ConfigError);
  Overrides o;
  o.sets.push_back("perception.period_s=0.25");
  EXPECT_DOUBLE_EQ(load_camera_config(file, "", o, 1, "/nonexistent").period_s, 0.25);
  std::filesystem::remove_all(dir);
}

TEST(CameraConfig, OverridesNeedAScenario) {
  Overrides o;
  o.sets.push_back("perception.period_s=0.25");
  EXPECT_THROW(load_camera_config("", "", o, 1, kSrc + "/src/camera"), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::camera
