// The vision's per-cycle blob record (Vision::blob_debug()) as its LCM message, for viewers.
#pragma once

#include "shoal/vision/vision.h"
#include "shoal/vision_blobs_t.hpp"

namespace shoal::vision {

// Fills `out` (reusing its storage) from the vision's last process() cycle, stamped as its
// estimate: the first vision_blobs_t::MAX_BLOBS blobs, the rest counted in num_omitted (twins
// beyond the cut read -1). After process_rays() the message holds no blobs.
void to_message(const Vision& v, vision_blobs_t* out);

}  // namespace shoal::vision
