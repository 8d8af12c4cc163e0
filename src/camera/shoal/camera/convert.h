// A captured frame made into what the vision takes (shoal/vision/cycle.h, check_image): one 8-bit
// channel, the lens model's size, row-major without padding. The vision thresholds the blue
// channel, so a colour frame gives its blue channel, not a luminance. Frames keep the camera's
// own orientation: the Bluebot's cameras deliver them turned by 180 degrees, and the images the
// simulator publishes are in that same raw orientation, so nothing is flipped or rotated here.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

namespace shoal::camera {

class FrameConverter {
 public:
  FrameConverter(int width_px, int height_px);

  // Writes width_px * height_px bytes to `out`. `in`: 8-bit, 1 channel (grey, as is), 3 (BGR, as
  // OpenCV delivers colour) or 4 (BGRA) channels (channel 0, blue). A frame of another size is
  // resized (area interpolation). Throws CameraError for another depth or channel count.
  void convert(const cv::Mat& in, uint8_t* out);

  // Whether the last frame converted had to be resized.
  bool resized() const { return resized_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  bool resized_ = false;
  cv::Mat blue_;  // reused: no allocation once the source's size is known
};

}  // namespace shoal::camera
