#include "shoal/camera/frame_source.h"

namespace shoal::camera {

std::unique_ptr<FrameSource> open_source(const SourceSpec& s, int width_px, int height_px) {
  if (s.kind == SourceKind::kPattern) return open_sequence(s);
  return open_video(s, width_px, height_px);
}

}  // namespace shoal::camera
