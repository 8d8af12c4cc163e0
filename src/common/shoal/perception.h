// Plain structs that cross module boundaries: what the vision reports about leaders and what the
// controller commands. The LCM messages carry exactly these fields (convert.h), so a core fed
// through the bus and a core fed in process see the same bits.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "shoal/bluebot.h"

namespace shoal {

struct LeaderObservation {
  double bearing_rad = 0.0;   // of LED1, positive to the right
  double pitch_rad = 0.0;     // of LED1, positive below
  double distance_m = 0.0;    // range to LED1
  double heading_rad = 0.0;   // leader yaw relative to the observer's x axis
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // LED1, observer's robot frame
  bool distance_valid = false;
  bool heading_valid = false;
  int num_blobs = 0;
};

struct LeaderEstimate {
  int64_t utime = 0;  // of the images (simulation microseconds)
  int64_t tick = -1;
  int robot_id = 0;
  bool seen = false;
  int num_blobs = 0;
  std::vector<LeaderObservation> leaders;  // nearest first
  float processing_ms = 0.0f;              // informational only
};

// Flapping frequency per fin, Hz, indexed by Fin (0 = off).
struct FinCommand {
  std::array<double, kNumFins> hz{0.0, 0.0, 0.0, 0.0};
  bool operator==(const FinCommand& o) const { return hz == o.hz; }
};

}  // namespace shoal
