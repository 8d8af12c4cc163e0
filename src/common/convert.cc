#include "shoal/convert.h"

#include <cstring>

namespace shoal {

void to_message(const LeaderEstimate& in, leader_estimate_t* out) {
  out->utime = in.utime;
  out->tick = in.tick;
  out->robot_id = in.robot_id;
  out->seen = in.seen;
  out->num_blobs = static_cast<int16_t>(in.num_blobs);
  out->num_leaders = static_cast<int16_t>(in.leaders.size());
  out->leaders.resize(in.leaders.size());
  for (size_t i = 0; i < in.leaders.size(); ++i) {
    const LeaderObservation& o = in.leaders[i];
    leader_obs_t& m = out->leaders[i];
    m.bearing_rad = o.bearing_rad;
    m.pitch_rad = o.pitch_rad;
    m.distance_m = o.distance_m;
    m.heading_rad = o.heading_rad;
    for (int k = 0; k < 3; ++k) m.position_m[k] = o.position_m[k];
    m.distance_valid = o.distance_valid;
    m.heading_valid = o.heading_valid;
    m.num_blobs = static_cast<int16_t>(o.num_blobs);
  }
  out->processing_ms = in.processing_ms;
}

bool from_message(const leader_estimate_t& in, LeaderEstimate* out) {
  if (in.num_leaders < 0 || static_cast<size_t>(in.num_leaders) != in.leaders.size()) return false;
  out->utime = in.utime;
  out->tick = in.tick;
  out->robot_id = in.robot_id;
  out->seen = in.seen;
  out->num_blobs = in.num_blobs;
  out->leaders.resize(in.leaders.size());
  for (size_t i = 0; i < in.leaders.size(); ++i) {
    const leader_obs_t& m = in.leaders[i];
    LeaderObservation& o = out->leaders[i];
    o.bearing_rad = m.bearing_rad;
    o.pitch_rad = m.pitch_rad;
    o.distance_m = m.distance_m;
    o.heading_rad = m.heading_rad;
    o.position_m = Eigen::Vector3d(m.position_m[0], m.position_m[1], m.position_m[2]);
    o.distance_valid = m.distance_valid;
    o.heading_valid = m.heading_valid;
    o.num_blobs = m.num_blobs;
  }
  out->processing_ms = in.processing_ms;
  return true;
}

fin_cmd_t to_message(const FinCommand& in, int64_t utime, int64_t tick, int robot_id) {
  fin_cmd_t m;
  m.utime = utime;
  m.tick = tick;
  m.robot_id = robot_id;
  m.caudal_hz = in.hz[kCaudal];
  m.pectoral_left_hz = in.hz[kPectoralLeft];
  m.pectoral_right_hz = in.hz[kPectoralRight];
  m.dorsal_hz = in.hz[kDorsal];
  return m;
}

FinCommand from_message(const fin_cmd_t& in) {
  FinCommand c;
  c.hz[kCaudal] = in.caudal_hz;
  c.hz[kPectoralLeft] = in.pectoral_left_hz;
  c.hz[kPectoralRight] = in.pectoral_right_hz;
  c.hz[kDorsal] = in.dorsal_hz;
  return c;
}

namespace {

// The header's encoding with size 0 and no data: everything but the pixels and the size field,
// which are its last 4 bytes.
image_t bare(const image_t& header) {
  image_t h;
  h.utime = header.utime;
  h.tick = header.tick;
  h.robot_id = header.robot_id;
  h.camera = header.camera;
  h.width = header.width;
  h.height = header.height;
  h.pixel_format = header.pixel_format;
  h.size = 0;
  return h;
}

}  // namespace

int encoded_image_size(const image_t& header) {
  return bare(header).getEncodedSize() + header.width * header.height;
}

int encode_image(const image_t& header, const uint8_t* pixels, uint8_t* out) {
  const image_t h = bare(header);
  const int head = h.getEncodedSize();
  h.encode(out, 0, head);
  const int32_t n = header.width * header.height;
  // The size field, big-endian as LCM writes it, then the pixels.
  const uint32_t be = static_cast<uint32_t>(n);
  out[head - 4] = static_cast<uint8_t>(be >> 24);
  out[head - 3] = static_cast<uint8_t>(be >> 16);
  out[head - 2] = static_cast<uint8_t>(be >> 8);
  out[head - 1] = static_cast<uint8_t>(be);
  std::memcpy(out + head, pixels, static_cast<size_t>(n));
  return head + n;
}

}  // namespace shoal
