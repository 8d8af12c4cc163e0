#include "shoal/vision/cycle.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace shoal::vision {

const char* image_error_name(ImageError e) {
  switch (e) {
    case ImageError::kNone: return "ok";
    case ImageError::kFormat: return "wrong pixel format (want GRAY8)";
    case ImageError::kSize: return "wrong width or height";
    case ImageError::kDataSize: return "size field or data length does not match width * height";
    case ImageError::kCamera: return "camera index not 0 or 1";
    case ImageError::kRobot: return "robot_id of another robot";
  }
  return "unknown";
}

namespace {

ImageError check_fields(const image_t& img, int64_t data_bytes, const LensParams& lens,
                        int robot_id) {
  if (img.pixel_format != image_t::FORMAT_GRAY8) return ImageError::kFormat;
  if (img.width != lens.width_px || img.height != lens.height_px) return ImageError::kSize;
  const int64_t want = static_cast<int64_t>(img.width) * img.height;
  if (img.size != want || data_bytes != want) return ImageError::kDataSize;
  if (img.camera != image_t::CAMERA_LEFT && img.camera != image_t::CAMERA_RIGHT) {
    return ImageError::kCamera;
  }
  if (img.robot_id != robot_id) return ImageError::kRobot;
  return ImageError::kNone;
}

// LCM's encoding: big-endian, fields in declaration order after the type's 8-byte hash.
uint64_t read_be(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

ImageError check_image(const image_t& img, const LensParams& lens, int robot_id) {
  return check_fields(img, static_cast<int64_t>(img.data.size()), lens, robot_id);
}

ImageError check_image(const ImageView& img, const LensParams& lens, int robot_id) {
  return check_fields(img.header, img.header.size, lens, robot_id);
}

bool read_image(const void* data, int size, ImageView* out) {
  // hash, utime, tick, robot_id, camera, width, height, pixel_format, size: 38 bytes.
  constexpr int kHeader = 8 + 8 + 8 + 4 + 1 + 2 + 2 + 1 + 4;
  if (size < kHeader) return false;
  const auto* p = static_cast<const uint8_t*>(data);
  if (static_cast<int64_t>(read_be(p, 8)) != image_t::getHash()) return false;
  image_t& h = out->header;
  h.utime = static_cast<int64_t>(read_be(p + 8, 8));
  h.tick = static_cast<int64_t>(read_be(p + 16, 8));
  h.robot_id = static_cast<int32_t>(read_be(p + 24, 4));
  h.camera = static_cast<int8_t>(read_be(p + 28, 1));
  h.width = static_cast<int16_t>(read_be(p + 29, 2));
  h.height = static_cast<int16_t>(read_be(p + 31, 2));
  h.pixel_format = static_cast<int8_t>(read_be(p + 33, 1));
  h.size = static_cast<int32_t>(read_be(p + 34, 4));
  h.data.clear();
  if (h.size < 0 || h.size != size - kHeader) return false;
  out->pixels = p + kHeader;
  return true;
}

CyclePairer::CyclePairer(int image_bytes, int64_t utime_window_us, Emit emit)
    : bytes_(image_bytes), window_us_(utime_window_us), emit_(std::move(emit)) {
  if (image_bytes <= 0) throw std::invalid_argument("CyclePairer: image_bytes must be positive");
  buf_[0].resize(static_cast<size_t>(image_bytes));
  buf_[1].resize(static_cast<size_t>(image_bytes));
}

bool CyclePairer::same_cycle(int slot, int64_t utime, int64_t tick) const {
  if (tick >= 0 || tick_[slot] >= 0) return tick == tick_[slot];
  return std::llabs(utime - utime_[slot]) <= window_us_;
}

void CyclePairer::emit_pending() {
  Cycle c;
  const int s = has_[0] ? 0 : 1;
  c.utime = utime_[s];
  c.tick = tick_[s];
  c.left = has_[0] ? buf_[0].data() : nullptr;
  c.right = has_[1] ? buf_[1].data() : nullptr;
  ++stats_.incomplete;
  has_[0] = has_[1] = false;
  emit_(c);
}

void CyclePairer::add(int camera, int64_t utime, int64_t tick, const uint8_t* data) {
  if (camera != 0 && camera != 1) throw std::invalid_argument("CyclePairer: camera must be 0 or 1");
  const int other = 1 - camera;
  if (has_[other] && same_cycle(other, utime, tick)) {
    // The partner completes the cycle: it is used where it lies (emit_ runs now), not copied.
    Cycle c;
    c.utime = std::min(utime, utime_[other]);
    c.tick = tick;
    c.left = camera == 0 ? data : buf_[0].data();
    c.right = camera == 1 ? data : buf_[1].data();
    has_[other] = false;
    ++stats_.complete;
    emit_(c);
    return;
  }
  const int pend = has_[0] ? 0 : (has_[1] ? 1 : -1);
  if (pend >= 0) {
    const bool older = (tick >= 0 && tick_[pend] >= 0) ? tick < tick_[pend] : utime < utime_[pend];
    if (older) {
      ++stats_.stale;
      return;
    }
    emit_pending();  // its partner never came (or this camera sent twice)
  }
  std::memcpy(buf_[camera].data(), data, static_cast<size_t>(bytes_));
  has_[camera] = true;
  utime_[camera] = utime;
  tick_[camera] = tick;
}

void CyclePairer::flush_through_tick(int64_t tick) {
  for (int s = 0; s < 2; ++s) {
    if (has_[s] && tick_[s] >= 0 && tick_[s] <= tick) {
      emit_pending();
      return;
    }
  }
}

void CyclePairer::flush() {
  if (pending()) emit_pending();
}

}  // namespace shoal::vision
