// Conversions between the plain structs of perception.h and their LCM messages.
#pragma once

#include "shoal/fin_cmd_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/perception.h"

namespace shoal {

// Fills `out` (reusing its storage) from an estimate.
void to_message(const LeaderEstimate& in, leader_estimate_t* out);
// Returns false when the message is inconsistent (e.g. num_leaders does not match the array).
bool from_message(const leader_estimate_t& in, LeaderEstimate* out);

fin_cmd_t to_message(const FinCommand& in, int64_t utime, int64_t tick, int robot_id);
FinCommand from_message(const fin_cmd_t& in);

}  // namespace shoal
