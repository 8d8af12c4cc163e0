#include "shoal/vision/blobs_message.h"

#include <algorithm>

namespace shoal::vision {
namespace {

// The message's constants are the enums' values: a viewer reads the roles by name.
static_assert(static_cast<int>(BlobRole::kUnused) == vision_blob_t::ROLE_UNUSED);
static_assert(static_cast<int>(BlobRole::kLed1) == vision_blob_t::ROLE_LED1);
static_assert(static_cast<int>(BlobRole::kLed2) == vision_blob_t::ROLE_LED2);
static_assert(static_cast<int>(BlobRole::kLed3) == vision_blob_t::ROLE_LED3);
static_assert(static_cast<int>(BlobRole::kReflection) == vision_blob_t::ROLE_REFLECTION);
static_assert(static_cast<int>(BlobRole::kDuplicate) == vision_blob_t::ROLE_DUPLICATE);
static_assert(static_cast<int>(BlobRole::kRejected) == vision_blob_t::ROLE_REJECTED);
static_assert(static_cast<int>(BlobRole::kLone) == vision_blob_t::ROLE_LONE);
static_assert(static_cast<int>(BlobReject::kNone) == vision_blob_t::REASON_NONE);
static_assert(static_cast<int>(BlobReject::kTooSmall) == vision_blob_t::REASON_TOO_SMALL);
static_assert(static_cast<int>(BlobReject::kTooBig) == vision_blob_t::REASON_TOO_BIG);
static_assert(static_cast<int>(BlobReject::kOverflow) == vision_blob_t::REASON_OVERFLOW);
static_assert(static_cast<int>(BlobReject::kOutsideView) == vision_blob_t::REASON_OUTSIDE_VIEW);
static_assert(static_cast<int>(BlobReject::kRim) == vision_blob_t::REASON_RIM);
static_assert(static_cast<int>(BlobReject::kTwoLeds) == vision_blob_t::REASON_TWO_LEDS);
static_assert(static_cast<int>(BlobReject::kAboveSnell) == vision_blob_t::REASON_ABOVE_SNELL);
static_assert(static_cast<int>(BlobReject::kPairTooSmall) ==
              vision_blob_t::REASON_PAIR_TOO_SMALL);
static_assert(static_cast<int>(BlobReject::kNotPublished) ==
              vision_blob_t::REASON_NOT_PUBLISHED);

}  // namespace

void to_message(const Vision& v, vision_blobs_t* out) {
  const LeaderEstimate& e = v.estimate();
  const std::vector<BlobDebug>& in = v.blob_debug();
  const int n = std::min(static_cast<int>(in.size()), static_cast<int>(vision_blobs_t::MAX_BLOBS));
  out->utime = e.utime;
  out->tick = e.tick;
  out->robot_id = e.robot_id;
  out->num_omitted = static_cast<int16_t>(static_cast<int>(in.size()) - n);
  out->num_blobs = static_cast<int16_t>(n);
  out->blobs.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const BlobDebug& b = in[static_cast<size_t>(i)];
    vision_blob_t& m = out->blobs[static_cast<size_t>(i)];
    m.camera = static_cast<int8_t>(b.camera);
    m.u_px = static_cast<float>(b.u_px);
    m.v_px = static_cast<float>(b.v_px);
    m.pixels = b.pixels;
    m.role = static_cast<int8_t>(b.role);
    m.reason = static_cast<int8_t>(b.reason);
    m.leader = static_cast<int16_t>(b.leader);
    m.twin = static_cast<int16_t>(b.twin < n ? b.twin : -1);
  }
}

}  // namespace shoal::vision
