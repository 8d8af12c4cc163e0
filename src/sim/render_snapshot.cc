#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "shoal/sim/renderer.h"

namespace shoal::sim {

void write_snapshots(Renderer& r, const std::vector<RobotPose>& robots, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("snapshot: cannot create directory " + dir + ": " + ec.message());
  r.set_scene(robots);
  cv::Mat img(r.height(), r.width(), CV_8UC1);
  for (const RobotPose& p : robots) {
    for (int camera = 0; camera < 2; ++camera) {
      r.render(p.id, camera, img.ptr<uint8_t>());
      const std::string path =
          dir + "/R" + std::to_string(p.id) + (camera == 0 ? "_left.png" : "_right.png");
      bool ok = false;
      try {
        ok = cv::imwrite(path, img);
      } catch (const cv::Exception& e) {
        throw std::runtime_error("snapshot: cannot write " + path + ": " + e.what());
      }
      if (!ok) throw std::runtime_error("snapshot: cannot write " + path);
    }
  }
}

}  // namespace shoal::sim
