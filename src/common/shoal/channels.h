// LCM channel names. Per-robot channels carry the robot id: SHOAL_R<id>_<KIND>.
#pragma once

#include <string>

namespace shoal::channels {

constexpr const char* kTruth = "SHOAL_TRUTH";
constexpr const char* kTick = "SHOAL_TICK";
constexpr const char* kHello = "SHOAL_HELLO";
constexpr const char* kRunInfo = "SHOAL_RUN_INFO";
constexpr const char* kRunSummary = "SHOAL_RUN_SUMMARY";

inline std::string robot(int id, const char* kind) {
  return "SHOAL_R" + std::to_string(id) + "_" + kind;
}
inline std::string cam_left(int id) { return robot(id, "CAM_LEFT"); }
inline std::string cam_right(int id) { return robot(id, "CAM_RIGHT"); }
inline std::string camera(int id, int cam) { return cam == 0 ? cam_left(id) : cam_right(id); }
inline std::string depth(int id) { return robot(id, "DEPTH"); }
inline std::string leader(int id) { return robot(id, "LEADER"); }
inline std::string blobs(int id) { return robot(id, "BLOBS"); }  // the vision's blob record
inline std::string fins(int id) { return robot(id, "FINS"); }
inline std::string led_rays(int id) { return robot(id, "LED_RAYS"); }
// Both frames of a cycle in shared memory (shm_images_t), on the robot's camera bus.
inline std::string cams_shm(int id) { return robot(id, "CAMS_SHM"); }

// The robot id of a per-robot channel SHOAL_R<id>_<KIND>, with its kind in *kind; -1 for any
// other channel.
inline int robot_of(const std::string& channel, std::string* kind) {
  constexpr size_t kPrefix = 7;  // "SHOAL_R"
  if (channel.compare(0, kPrefix, "SHOAL_R") != 0) return -1;
  size_t i = kPrefix;
  int id = 0;
  while (i < channel.size() && channel[i] >= '0' && channel[i] <= '9' && i < kPrefix + 6) {
    id = id * 10 + (channel[i] - '0');
    ++i;
  }
  if (i == kPrefix || i >= channel.size() || channel[i] != '_') return -1;
  if (kind) kind->assign(channel, i + 1, std::string::npos);
  return id;
}

}  // namespace shoal::channels
