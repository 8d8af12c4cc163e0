// What a --left/--right SRC names: a V4L2 device, a recorded image sequence or a video file.
// Rules over the text alone (same_device also resolves symlinks), tested without devices.
#pragma once

#include <stdexcept>
#include <string>

namespace shoal::camera {

// Bad input from the command line or a source (missing device, unreadable file, a switch
// command that fails): the message names what and says why.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class SourceKind {
  kDevice,   // a V4L2 device path: /dev/video0, /dev/v4l/by-id/...
  kIndex,    // a V4L2 device by number: 0 is /dev/video0
  kPattern,  // an image sequence: a printf pattern with one integer conversion, left_%04d.png
  kFile,     // a video file, read through OpenCV's videoio (FFmpeg, GStreamer)
};
const char* source_kind_name(SourceKind k);

struct SourceSpec {
  SourceKind kind = SourceKind::kFile;
  std::string text;  // as given on the command line: names the source in every message
  std::string path;  // the device path (kDevice, kIndex: /dev/video<index>), pattern or file
  int index = -1;    // kIndex only
};

// Rules, in order: only digits -> kIndex; starts with /dev/ -> kDevice; holds one integer
// conversion (%d, %04d, %i, %u; %% is a literal %) -> kPattern; anything else -> kFile. Throws
// CameraError for an empty text, an index past 1023, or a pattern with more than one conversion
// or another conversion (%s).
SourceSpec parse_source(const std::string& text);

// The file name of frame `index` of a kPattern source.
std::string sequence_file(const SourceSpec& s, int index);

// True when both name the same V4L2 device (/dev/video0 and 0 do, and a symlink to it); false
// for files.
bool same_device(const SourceSpec& a, const SourceSpec& b);

}  // namespace shoal::camera
