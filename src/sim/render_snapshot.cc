// PNG snapshots of the cameras. libpng is called directly rather than through OpenCV's
// imgcodecs: that module brings GDAL and some 140 shared libraries into every simulator start,
// a tenth of a second of symbol binding for runs that never write an image.
#include <png.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "shoal/sim/renderer.h"

namespace shoal::sim {

void write_png_gray(const std::string& path, const uint8_t* pixels, int width, int height) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(width);
  img.height = static_cast<png_uint_32>(height);
  img.format = PNG_FORMAT_GRAY;
  if (!png_image_write_to_file(&img, path.c_str(), 0, pixels, width, nullptr)) {
    const std::string why = img.message[0] ? img.message : "unknown error";
    png_image_free(&img);
    throw std::runtime_error("snapshot: cannot write " + path + ": " + why);
  }
}

void write_snapshots(Renderer& r, const std::vector<RobotPose>& robots, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("snapshot: cannot create directory " + dir + ": " + ec.message());
  r.set_scene(robots);
  std::vector<uint8_t> img(static_cast<size_t>(r.width()) * r.height());
  for (const RobotPose& p : robots) {
    for (int camera = 0; camera < 2; ++camera) {
      r.render(p.id, camera, img.data());
      write_png_gray(dir + "/R" + std::to_string(p.id) + (camera == 0 ? "_left.png" : "_right.png"),
                     img.data(), r.width(), r.height());
    }
  }
}

}  // namespace shoal::sim
