#include "shoal/camera/capture.h"

#include <stdexcept>

namespace shoal::camera {

CameraSources open_cameras(const SourceSpec& left, const SourceSpec& right, bool with_switch,
                           int width_px, int height_px) {
  CameraSources c;
  const bool shared = same_device(left, right);
  if (shared && !with_switch) {
    throw CameraError("--left and --right both name the device " + left.path +
                      ": two cameras on one device need a multi-camera adapter and --switch CMD");
  }
  auto open = [&](const SourceSpec& s, const char* side) {
    try {
      return open_source(s, width_px, height_px);
    } catch (const CameraError& e) {
      throw CameraError(std::string(side) + " camera: " + e.what());
    }
  };
  c.owned[0] = open(left, "left");
  c.left = c.owned[0].get();
  if (shared) {
    c.right = c.left;  // one device behind the adapter: opened once
  } else {
    c.owned[1] = open(right, "right");
    c.right = c.owned[1].get();
  }
  return c;
}

CameraPair::CameraPair(FrameSource* left, FrameSource* right, const SwitchCommand* sw,
                       const CaptureOptions& opt)
    : src_{left, right},
      switch_(sw),
      opt_(opt),
      conv_{FrameConverter(opt.width_px, opt.height_px),
            FrameConverter(opt.width_px, opt.height_px)} {
  if (!left || !right) throw std::invalid_argument("CameraPair: both sources are needed");
  if (!opt_.now_us) throw std::invalid_argument("CameraPair: a clock is needed");
  for (Side s : {Side::kLeft, Side::kRight}) {
    image_t& m = msg_[s == Side::kLeft ? 0 : 1];
    m.utime = 0;
    m.tick = -1;  // hardware frames: the vision pairs them by utime
    m.robot_id = opt.robot_id;
    m.camera = static_cast<int8_t>(camera_index(s));
    m.width = static_cast<int16_t>(opt.width_px);
    m.height = static_cast<int16_t>(opt.height_px);
    m.pixel_format = image_t::FORMAT_GRAY8;
    m.size = opt.width_px * opt.height_px;
    m.data.assign(static_cast<size_t>(m.size), 0);
  }
}

std::string CameraPair::name(Side s) const {
  return std::string(side_name(s)) + " camera " + src_[s == Side::kLeft ? 0 : 1]->spec().text;
}

CycleOutcome CameraPair::grab(Side s) {
  const int i = s == Side::kLeft ? 0 : 1;
  if (switch_) {
    try {
      switch_->select(s);
    } catch (const CameraError& e) {
      throw CameraError(name(s) + ": " + e.what());
    }
  }
  FrameSource& src = *src_[i];
  CycleOutcome out;
  out.side = s;
  std::string why;
  ReadStatus st = src.read(&frame_, &why);
  if (st == ReadStatus::kEnd && opt_.loop && src.rewind()) st = src.read(&frame_, &why);
  if (st == ReadStatus::kEnd) {
    out.status = CycleStatus::kEnded;
    out.message = name(s) + ": " + source_kind_name(src.spec().kind) + " ended after " +
                  std::to_string(src.frames()) + " frames";
    return out;
  }
  if (st == ReadStatus::kFailed) {
    out.status = CycleStatus::kFailed;
    out.message = name(s) + " " + why;
    return out;
  }
  try {
    conv_[i].convert(frame_, msg_[i].data.data());
  } catch (const CameraError& e) {
    throw CameraError(name(s) + ": " + e.what());
  }
  return out;
}

CycleOutcome CameraPair::capture() {
  CycleOutcome right = grab(Side::kRight);
  if (right.status != CycleStatus::kCaptured) return right;
  const int64_t utime = opt_.now_us();  // the capture time of the cycle: its first frame's
  CycleOutcome left = grab(Side::kLeft);
  if (left.status != CycleStatus::kCaptured) return left;
  msg_[0].utime = msg_[1].utime = utime;
  ++cycles_;
  return left;
}

}  // namespace shoal::camera
