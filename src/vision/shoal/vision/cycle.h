// What the shell needs between the bus and the vision core, kept here so it is tested without a
// bus: validating incoming images, and pairing the left and right image of one perception cycle.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "shoal/image_t.hpp"
#include "shoal/lens.h"

namespace shoal::vision {

enum class ImageError { kNone, kFormat, kSize, kDataSize, kCamera, kRobot };
const char* image_error_name(ImageError e);

// Checks an image against the lens (width, height), GRAY8 format, size fields and the data
// length, its camera index (0 or 1) and the robot it belongs to.
ImageError check_image(const image_t& img, const LensParams& lens, int robot_id);

// An encoded image_t read where it lies: every field but `data` into `header` (its data left
// empty), and the pixels as a pointer into the message, so that a 49 KB image is not copied to
// be looked at.
struct ImageView {
  image_t header;
  const uint8_t* pixels = nullptr;
};
// False when the bytes are not one whole image_t: another type, truncated, a negative size or
// one that disagrees with the message's length.
bool read_image(const void* data, int size, ImageView* out);
// check_image's rules for a view (its data length is header.size, which read_image checked).
ImageError check_image(const ImageView& img, const LensParams& lens, int robot_id);

// One perception cycle: either image may be missing (nullptr).
struct Cycle {
  int64_t utime = 0;
  int64_t tick = -1;
  const uint8_t* left = nullptr;
  const uint8_t* right = nullptr;
};

struct PairerStats {
  uint64_t complete = 0;    // cycles with both images
  uint64_t incomplete = 0;  // cycles processed with one camera only
  uint64_t stale = 0;       // images older than the pending one, dropped
};

// Pairs images by tick (simulation) or, when tick == -1 (hardware), by utime within a window.
// Holds at most one pending image; an image of another cycle, or a flush, releases it alone.
// Buffers are sized at construction; add() copies a cycle's first image into them and never
// allocates.
class CyclePairer {
 public:
  using Emit = std::function<void(const Cycle&)>;
  CyclePairer(int image_bytes, int64_t utime_window_us, Emit emit);

  // `data` must hold image_bytes bytes; camera 0 = left, 1 = right. The image that completes a
  // cycle is passed to the emit callback as it is, so `data` must stay valid during the call.
  void add(int camera, int64_t utime, int64_t tick, const uint8_t* data);
  // Releases a pending image whose tick is <= tick (the sim's tick_t follows its images).
  void flush_through_tick(int64_t tick);
  void flush();  // releases whatever is pending
  bool pending() const { return has_[0] || has_[1]; }
  const PairerStats& stats() const { return stats_; }

 private:
  bool same_cycle(int slot, int64_t utime, int64_t tick) const;
  void emit_pending();

  int bytes_;
  int64_t window_us_;
  Emit emit_;
  std::vector<uint8_t> buf_[2];
  bool has_[2] = {false, false};
  int64_t utime_[2] = {0, 0}, tick_[2] = {-1, -1};
  PairerStats stats_;
};

}  // namespace shoal::vision
