// LED parsing by pitch order, the rule of the authors' simulator: each leader's three LEDs come
// as one group of exact rays; the two highest in view (smallest pitch) are LED1 and LED3 and
// the lowest is LED2; of the two, the one at LED2's azimuth (within 1 degree) is LED1, else the
// higher one. The pair gives the range from the x components of the rays (LED2 86 mm below
// LED1), LED3 the heading. Seen from straight behind or ahead, LED1 and LED3 share LED2's
// azimuth and the higher of the two is taken as LED1, right or wrong, as the authors' robots do.
#pragma once

#include <Eigen/Core>

#include "shoal/bluebot.h"
#include "shoal/perception.h"

namespace shoal::vision {

// One leader from its three rays (robot frame, unit or not). False when a ray is not finite or
// the geometry gives no finite position; the observation is then left unchanged.
bool parse_pitch_order(const Eigen::Vector3d rays[3], const BluebotModel& robot,
                       LeaderObservation* out);

}  // namespace shoal::vision
