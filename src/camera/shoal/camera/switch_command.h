// The multi-camera adapter: on the Bluebot both cameras share the Pi's single camera connector,
// and the adapter is switched to one camera before each capture. shoal-camera's --switch CMD is
// run as `CMD left` or `CMD right` by /bin/sh and waited for.
#pragma once

#include <string>

namespace shoal::camera {

enum class Side { kLeft, kRight };
const char* side_name(Side s);  // "left", "right"
// The camera index image_t carries (image_t::CAMERA_LEFT, CAMERA_RIGHT).
int camera_index(Side s);

class SwitchCommand {
 public:
  // `timeout_s`: how long one switch may take before it is killed and reported.
  explicit SwitchCommand(std::string command, double timeout_s = 5.0);

  // Runs `/bin/sh -c "COMMAND SIDE"` and waits until it exits. Throws CameraError naming the
  // command line when it cannot be started, exits non-zero, dies of a signal, or runs past the
  // timeout (it is then killed, with anything it started).
  void select(Side side) const;

  const std::string& command() const { return command_; }

 private:
  std::string command_;
  double timeout_s_;
};

}  // namespace shoal::camera
