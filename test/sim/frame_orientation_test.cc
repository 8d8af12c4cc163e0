// The rendered frames are the frames the robot's cameras deliver: the Bluebot's camera modules are
// mounted upside down, so a raw frame is the upright view turned by 180 degrees (raw pixel
// (row, col) = upright pixel (H - 1 - row, W - 1 - col), lcmtypes/shoal_image_t.lcm). Checked
// against ground truth and the mounting facts only (BLUEBOT.md), never against shoal's vision:
// a leader is placed at a known pose relative to a follower, the true direction of each of its
// LEDs is put into the camera's upright frame (built here from the facts: optical axis horizontal
// at the camera's azimuth, image down along the robot's z), projected with the lens model
// (OCamCalib, which is of the upright view) and turned by 180 degrees; the bright blobs of the
// raw frame, found here by a plain flood fill, must lie there. On upright images every blob
// would be mirrored through the image centre, tens of pixels away.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "shoal/frames.h"
#include "shoal/lens.h"
#include "shoal/sim/renderer.h"

namespace shoal::sim {
namespace {

constexpr int kThreshold = 40;    // the robots' threshold on the blue channel (BLUEBOT.md)
constexpr double kTolPx = 1.5;    // a blob's centroid from the LED's projection (render_test: < 1)

// A bright blob of a raw frame: 8-connected pixels above kThreshold, intensity-weighted centroid.
struct RawBlob {
  double row = 0.0, col = 0.0;
  int pixels = 0;
};

std::vector<RawBlob> bright_blobs(const std::vector<uint8_t>& img, int w, int h) {
  std::vector<RawBlob> out;
  std::vector<uint8_t> seen(img.size(), 0);
  std::vector<int> stack;
  for (int start = 0; start < w * h; ++start) {
    if (img[start] <= kThreshold || seen[start]) continue;
    double s = 0.0, sr = 0.0, sc = 0.0;
    RawBlob b;
    stack.assign(1, start);
    seen[start] = 1;
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      const int row = p / w, col = p % w;
      s += img[p];
      sr += img[p] * row;
      sc += img[p] * col;
      ++b.pixels;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int r2 = row + dr, c2 = col + dc;
          if (r2 < 0 || c2 < 0 || r2 >= h || c2 >= w) continue;
          const int q = r2 * w + c2;
          if (img[q] > kThreshold && !seen[q]) {
            seen[q] = 1;
            stack.push_back(q);
          }
        }
      }
    }
    b.row = sr / s;
    b.col = sc / s;
    out.push_back(b);
  }
  return out;
}

// The camera's upright frame in the robot frame, from the mounting facts: z the optical axis,
// horizontal at `azimuth` (positive to the right); y image down, the robot's z (robots never roll
// or pitch); x image right, completing a right-handed frame (OpenCV's convention, the lens's).
Eigen::Matrix3d upright_camera_in_robot(double azimuth) {
  const Eigen::Vector3d axis(std::cos(azimuth), std::sin(azimuth), 0.0);
  const Eigen::Vector3d down(0.0, 0.0, 1.0);
  Eigen::Matrix3d m;
  m.col(0) = down.cross(axis);
  m.col(1) = down;
  m.col(2) = axis;
  return m;
}

// A leader relative to the follower: LED1 at a bearing and pitch (positive below) and a range,
// in the follower's frame; its heading broadside to the line of sight, so that LED3 stands apart
// from LED1 and LED2.
struct Case {
  std::string name;
  double bearing_deg, pitch_deg, range_m;
};

struct Expected {
  double row, col;  // raw frame
};

class FrameOrientation : public ::testing::Test {
 protected:
  FrameOrientation()
      : model_(load_bluebot_file(SHOAL_SOURCE_DIR "/config/bluebot.yaml")), lens_(model_.lens) {
    tank_.type = "cylinder";  // deep and wide: walls, floor and surface far from the robots
    tank_.diameter_m = 8.0;
    tank_.depth_m = 5.0;
    params_.reflection_factor = 0.0;  // the LEDs' blobs only, no mirror images
  }

  // The follower's pose and the leader's for case c; fills, per camera, where each LED the lens
  // sees must appear in the raw frame.
  std::vector<RobotPose> scene(const Case& c, std::vector<Expected> expected[2]) const {
    const double follower_yaw = 0.7;  // not 0: the robot's yaw is part of the chain
    const Eigen::Vector3d follower(0.3, -0.4, 2.5);
    const Eigen::Matrix3d to_world = rot_z(follower_yaw);
    const double b = deg2rad(c.bearing_deg), p = deg2rad(c.pitch_deg);
    const Eigen::Vector3d led1_rel =
        c.range_m * Eigen::Vector3d(std::cos(p) * std::cos(b), std::cos(p) * std::sin(b),
                                    std::sin(p));
    const RobotPose leader{1, follower + to_world * led1_rel, follower_yaw + b + kPi / 2, true};
    for (int cam = 0; cam < 2; ++cam) {
      expected[cam].clear();
      const Eigen::Vector3d cam_pos = follower + to_world * model_.cameras[cam].position_m;
      const Eigen::Matrix3d cam_to_world =
          to_world * upright_camera_in_robot(model_.cameras[cam].azimuth_rad);
      for (const Eigen::Vector3d& led : model_.leds_m) {
        const Eigen::Vector3d world = leader.position_m + rot_z(leader.yaw_rad) * led;
        double u, v;  // upright pixel (column, row)
        if (!lens_.ray_to_pixel(cam_to_world.transpose() * (world - cam_pos), &u, &v)) continue;
        expected[cam].push_back({lens_.height() - 1 - v, lens_.width() - 1 - u});
      }
    }
    return {RobotPose{0, follower, follower_yaw, false}, leader};
  }

  // Renders camera `cam` of the follower and checks that the raw frame's bright blobs are
  // exactly the expected LEDs, each within kTolPx. Returns the blobs.
  std::vector<RawBlob> check_camera(Renderer& r, const Case& c, int cam,
                                    const std::vector<Expected>& expected) const {
    const int w = r.width(), h = r.height();
    std::vector<uint8_t> img(static_cast<size_t>(w * h));
    r.render(0, cam, img.data());
    const std::vector<RawBlob> blobs = bright_blobs(img, w, h);
    EXPECT_EQ(blobs.size(), expected.size()) << c.name << " camera " << cam;
    for (const Expected& e : expected) {
      double best = 1e9;
      for (const RawBlob& b : blobs) {
        best = std::min(best, std::hypot(b.row - e.row, b.col - e.col));
      }
      EXPECT_LT(best, kTolPx) << c.name << " camera " << cam << ": no blob at raw (row " << e.row
                              << ", col " << e.col << ")";
      // Where an upright image would have put it: far away, so this check tells them apart.
      EXPECT_GT(std::hypot(2.0 * e.row - (h - 1), 2.0 * e.col - (w - 1)), 20.0) << c.name;
      std::printf("%-26s camera %d: LED at raw (%6.2f, %6.2f), blob %.3f px off\n",
                  c.name.c_str(), cam, e.row, e.col, best);
    }
    return blobs;
  }

  // The cases of LedBlobsLieWhereGroundTruthPutsThemInTheRawFrame, with params_.
  void check_cases();

  BluebotModel model_;
  FisheyeLens lens_;
  TankSpec tank_;
  RenderParams params_;
};

TEST_F(FrameOrientation, CamerasAreMountedAsTheFactsSheetSays) {
  // The qualitative checks below rest on these: left at -80 degrees, right at +80.
  EXPECT_DOUBLE_EQ(rad2deg(model_.cameras[0].azimuth_rad), -80.0);
  EXPECT_DOUBLE_EQ(rad2deg(model_.cameras[1].azimuth_rad), 80.0);
  EXPECT_EQ(lens_.width(), 256);
  EXPECT_EQ(lens_.height(), 192);
}

// Each case's LEDs in each camera that sees them, at the lens model's projection turned by 180
// degrees; and the facts directly: a leader above the follower shows in the lower half of the
// raw frame (the upright view's top is the raw frame's bottom), one below in the upper half; the
// side ahead is the upright view's left in the right camera (looking right, ahead is on the
// left) and its right in the left camera, so in the raw frames ahead lies right in the right
// camera and left in the left camera. At face_px 128 the cube's atlas needs the renderer's 32-bit
// lookup table, at 96 its 16-bit one: both are checked.
TEST_F(FrameOrientation, LedBlobsLieWhereGroundTruthPutsThemInTheRawFrame) {
  for (int face_px : {96, 128}) {
    params_.face_px = face_px;
    check_cases();
  }
}

void FrameOrientation::check_cases() {
  Renderer r(model_, tank_, params_, 1);
  const int w = r.width(), h = r.height();
  const std::vector<Case> cases = {
      {"ahead-left, above", -40.0, -30.0, 0.5},
      {"ahead-right, below", 40.0, 30.0, 0.5},
      {"behind-right, above", 125.0, -25.0, 0.55},
      {"behind-left, below", -125.0, 25.0, 0.55},
      {"right, above", 80.0, -35.0, 0.5},
      {"left, below", -80.0, 35.0, 0.5},
  };
  for (const Case& c : cases) {
    std::vector<Expected> expected[2];
    r.set_scene(scene(c, expected));
    // The camera on the leader's side sees all three LEDs; the other one's axis is 120 degrees
    // or more away, beyond its 95-degree half field: it shows nothing (check_camera checks it).
    const int side = c.bearing_deg > 0.0 ? 1 : 0;
    ASSERT_EQ(expected[side].size(), 3u) << c.name;
    for (int cam = 0; cam < 2; ++cam) {
      const std::vector<RawBlob> blobs = check_camera(r, c, cam, expected[cam]);
      if (cam != side) continue;
      ASSERT_EQ(blobs.size(), 3u) << c.name;
      const double off_front = std::fabs(c.bearing_deg);
      for (const RawBlob& b : blobs) {
        if (c.pitch_deg != 0.0) {
          const bool lower_half = b.row > h / 2.0;
          EXPECT_EQ(lower_half, c.pitch_deg < 0.0) << c.name << ": above shows low, below high";
        }
        if (off_front < 60.0 || off_front > 100.0) {
          // Right camera: ahead right, behind left; left camera: the other way round.
          const bool right_half = b.col > w / 2.0;
          EXPECT_EQ(right_half, (cam == 1) == (off_front < 60.0)) << c.name << " camera " << cam;
        }
      }
    }
  }
}

// From the image and the LED layout alone: LED2 is 86 mm straight below LED1 and LED3 86 mm ahead
// of LED1 at its height. A level leader on the right camera's axis, broadside, shows LED1 and
// LED2 stacked in one column and LED3 beside LED1 in LED1's row; so of the stacked pair, the blob
// in LED3's row is LED1, and LED2, lower in the world, must be the upper blob of the raw frame.
TEST_F(FrameOrientation, TheLowerLedIsTheUpperBlobOfTheRawFrame) {
  Renderer r(model_, tank_, params_, 1);
  std::vector<Expected> expected[2];
  r.set_scene(scene({"right, level", 80.0, 0.0, 0.6}, expected));
  std::vector<uint8_t> img(static_cast<size_t>(r.width() * r.height()));
  r.render(0, 1, img.data());
  const std::vector<RawBlob> blobs = bright_blobs(img, r.width(), r.height());
  ASSERT_EQ(blobs.size(), 3u);
  int a = -1, b = -1, third = -1;  // the stacked pair and LED3
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    if (std::fabs(blobs[i].col - blobs[j].col) < 2.0) {
      a = i;
      b = j;
      third = k;
    }
  }
  ASSERT_GE(a, 0) << "no two blobs in one column";
  const bool a_is_led1 = std::fabs(blobs[a].row - blobs[third].row) <
                         std::fabs(blobs[b].row - blobs[third].row);
  const RawBlob& led1 = blobs[a_is_led1 ? a : b];
  const RawBlob& led2 = blobs[a_is_led1 ? b : a];
  EXPECT_NEAR(led1.row, blobs[third].row, 1.0);  // LED3 at LED1's height
  EXPECT_LT(led2.row, led1.row - 5.0);           // LED2 below in the world, above in the frame
  std::printf("raw rows: LED1 %.2f, LED2 %.2f, LED3 %.2f\n", led1.row, led2.row,
              blobs[third].row);
}

}  // namespace
}  // namespace shoal::sim
