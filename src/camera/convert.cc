#include "shoal/camera/convert.h"

#include <opencv2/imgproc.hpp>

#include <string>

#include "shoal/camera/source.h"

namespace shoal::camera {

FrameConverter::FrameConverter(int width_px, int height_px)
    : width_(width_px), height_(height_px) {
  if (width_px <= 0 || height_px <= 0) {
    throw CameraError("frame size must be positive, got " + std::to_string(width_px) + " x " +
                      std::to_string(height_px));
  }
}

void FrameConverter::convert(const cv::Mat& in, uint8_t* out) {
  if (in.empty()) throw CameraError("an empty frame");
  if (in.depth() != CV_8U || (in.channels() != 1 && in.channels() != 3 && in.channels() != 4)) {
    throw CameraError("unsupported frame: " + std::to_string(in.channels()) +
                      " channels of depth " + std::to_string(in.depth()) +
                      " (want 8-bit grey, BGR or BGRA)");
  }
  cv::Mat dst(height_, width_, CV_8UC1, out);  // writes straight into `out`
  const cv::Mat* grey = &in;
  if (in.channels() != 1) {
    cv::extractChannel(in, blue_, 0);  // OpenCV's channel order is B, G, R(, A)
    grey = &blue_;
  }
  resized_ = grey->cols != width_ || grey->rows != height_;
  if (resized_) {
    cv::resize(*grey, dst, dst.size(), 0.0, 0.0, cv::INTER_AREA);
  } else {
    grey->copyTo(dst);
  }
}

}  // namespace shoal::camera
