// The robot's two cameras, one capture cycle at a time: the right camera, then the left, as the
// Bluebot captures them (the Pi has one camera connector; a multi-camera adapter, switched by
// --switch, puts one camera on it at a time). Each frame is converted (convert.h) into the
// image_t the simulator publishes for that camera: same channel, type and fields, tick -1 (the
// hardware's), both stamped with the cycle's capture time, so that the vision pairs them by
// utime (shoal/vision/cycle.h). No bus and no clock of its own: the shell publishes the images
// and passes the clock.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "shoal/camera/convert.h"
#include "shoal/camera/frame_source.h"
#include "shoal/camera/source.h"
#include "shoal/camera/switch_command.h"
#include "shoal/image_t.hpp"

namespace shoal::camera {

// The sources behind the two cameras. With a switch and the same device for both, the device
// is opened once and both sides read it.
struct CameraSources {
  std::unique_ptr<FrameSource> owned[2];
  FrameSource* left = nullptr;
  FrameSource* right = nullptr;
};
// Opens both (open_source). Throws CameraError naming the side and the source: one that cannot
// be opened, or the same device for both sides without a switch (two cameras cannot share one
// device without a multi-camera adapter).
CameraSources open_cameras(const SourceSpec& left, const SourceSpec& right, bool with_switch,
                           int width_px, int height_px);

struct CaptureOptions {
  int robot_id = 0;
  int width_px = 256;  // the lens model's image size (BluebotModel::lens)
  int height_px = 192;
  bool loop = false;   // a finite source starts again at its end
  // The capture time stamped on both images, microseconds: called once the right frame is in.
  std::function<int64_t()> now_us;
};

enum class CycleStatus {
  kCaptured,  // both images are ready (image())
  kEnded,     // a finite source ended: nothing of this cycle is published
  kFailed,    // a source stopped delivering frames, or an image did not decode
};

struct CycleOutcome {
  CycleStatus status = CycleStatus::kCaptured;
  Side side = Side::kRight;  // the camera that ended or failed
  std::string message;       // names it: "left camera /dev/video0 stopped delivering frames ..."
};

class CameraPair {
 public:
  // `left` and `right` may be one source (a shared device). `sw` may be nullptr (no adapter).
  CameraPair(FrameSource* left, FrameSource* right, const SwitchCommand* sw,
             const CaptureOptions& opt);

  // One cycle: for the right camera, then the left, the switch (if any) and a frame. Throws
  // CameraError (naming the side) when the switch fails or a frame cannot be converted.
  CycleOutcome capture();

  // The cycle's messages, valid until the next capture(); publish the right one first, as the
  // simulator does.
  const image_t& image(Side s) const { return msg_[s == Side::kLeft ? 0 : 1]; }
  uint64_t cycles() const { return cycles_; }
  // Whether the side's frames are resized to the lens model's size (the source's size differs).
  bool resized(Side s) const { return conv_[s == Side::kLeft ? 0 : 1].resized(); }
  // "left camera /dev/video0": how messages name a side.
  std::string name(Side s) const;

 private:
  CycleOutcome grab(Side s);

  FrameSource* src_[2];
  const SwitchCommand* switch_;
  CaptureOptions opt_;
  FrameConverter conv_[2];
  image_t msg_[2];
  cv::Mat frame_;
  uint64_t cycles_ = 0;
};

}  // namespace shoal::camera
