// LCM channel names. Per-robot channels carry the robot id: SHOAL_R<id>_<KIND>.
#pragma once

// The names themselves are the protocol's constants (shoal/protocol.h, cmake/ShoalProtocol.cmake).
#include <cstring>
#include <string>

#include "shoal/protocol.h"

namespace shoal::channels {

constexpr const char* kTruth = protocol::kTruth;
constexpr const char* kTick = protocol::kTick;
constexpr const char* kHello = protocol::kHello;
constexpr const char* kRunInfo = protocol::kRunInfo;
constexpr const char* kRunSummary = protocol::kRunSummary;

inline std::string robot(int id, const char* kind) {
  return protocol::kRobotPrefix + std::to_string(id) + "_" + kind;
}
inline std::string cam_left(int id) { return robot(id, protocol::kCamLeft); }
inline std::string cam_right(int id) { return robot(id, protocol::kCamRight); }
inline std::string camera(int id, int cam) { return cam == 0 ? cam_left(id) : cam_right(id); }
inline std::string depth(int id) { return robot(id, protocol::kDepth); }
inline std::string leader(int id) { return robot(id, protocol::kLeader); }
inline std::string blobs(int id) { return robot(id, protocol::kBlobs); }  // the blob record
inline std::string fins(int id) { return robot(id, protocol::kFins); }
inline std::string led_rays(int id) { return robot(id, protocol::kLedRays); }
// Both frames of a cycle in shared memory (shm_images_t), on the robot's camera bus.
inline std::string cams_shm(int id) { return robot(id, protocol::kCamsShm); }

// The robot id of a per-robot channel SHOAL_R<id>_<KIND>, with its kind in *kind; -1 for any
// other channel.
inline int robot_of(const std::string& channel, std::string* kind) {
  const size_t kPrefix = std::strlen(protocol::kRobotPrefix);
  if (channel.compare(0, kPrefix, protocol::kRobotPrefix) != 0) return -1;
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
