// Conversions between the plain structs of perception.h and their LCM messages.
#pragma once

#include <cstdint>

#include "shoal/fin_cmd_t.hpp"
#include "shoal/image_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/perception.h"

namespace shoal {

// Fills `out` (reusing its storage) from an estimate.
void to_message(const LeaderEstimate& in, leader_estimate_t* out);
// Returns false when the message is inconsistent (e.g. num_leaders does not match the array).
bool from_message(const leader_estimate_t& in, LeaderEstimate* out);

fin_cmd_t to_message(const FinCommand& in, int64_t utime, int64_t tick, int robot_id);
FinCommand from_message(const fin_cmd_t& in);

// An image_t's LCM encoding straight from its pixels, without first copying them into the
// message's `data`: `header` gives every field but `data` and `size` (its `data` is ignored),
// `pixels` the header.width * header.height bytes. encoded_image_size is the encoding's length;
// encode_image writes it to `out`, which must hold that many bytes, and returns it. The bytes
// are image_t::encode's (messages_test checks).
int encoded_image_size(const image_t& header);
int encode_image(const image_t& header, const uint8_t* pixels, uint8_t* out);

}  // namespace shoal
