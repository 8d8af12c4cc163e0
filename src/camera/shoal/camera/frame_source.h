// Where frames come from: a V4L2 device or a video file (OpenCV's videoio, video_source.cc) or a
// recorded image sequence (cv::imread, sequence_source.cc). The capture cycle (capture.h) sees
// only this interface, so tests give it sources of their own.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>

#include "shoal/camera/source.h"

namespace shoal::camera {

enum class ReadStatus {
  kFrame,   // *frame holds the next frame
  kEnd,     // a finite source (sequence, file) has no more frames
  kFailed,  // the source stopped delivering (a device's read failed, an image did not decode)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame, valid until the next call. On kFailed, *why says what happened.
  virtual ReadStatus read(cv::Mat* frame, std::string* why) = 0;
  // Back to the first frame (--loop); false when the source cannot (a device).
  virtual bool rewind() = 0;
  virtual const SourceSpec& spec() const = 0;
  // Frames delivered since it was opened (or last rewound).
  virtual int frames() const = 0;
};

// Opens `s`. A device is asked for `width_px` x `height_px` frames (it may deliver another size,
// which the converter resizes). Throws CameraError naming the source and why it cannot be used
// (no such device or file, not readable, does not decode, not a video); never blocks longer
// than the device's own open.
std::unique_ptr<FrameSource> open_source(const SourceSpec& s, int width_px, int height_px);

// The two backends, for open_source and the tests.
std::unique_ptr<FrameSource> open_video(const SourceSpec& s, int width_px, int height_px);
std::unique_ptr<FrameSource> open_sequence(const SourceSpec& s);

}  // namespace shoal::camera
