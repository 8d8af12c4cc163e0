#include "shoal/camera/source.h"

#include <cstdio>
#include <filesystem>
#include <vector>

namespace shoal::camera {

const char* source_kind_name(SourceKind k) {
  switch (k) {
    case SourceKind::kDevice: return "device";
    case SourceKind::kIndex: return "device index";
    case SourceKind::kPattern: return "image sequence";
    case SourceKind::kFile: return "video file";
  }
  return "source";
}

namespace {

constexpr int kMaxIndex = 1023;

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// Counts the printf conversions of `s`; *integer is false when one is not an integer one.
int conversions(const std::string& s, bool* integer) {
  *integer = true;
  int n = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') continue;
    if (i + 1 < s.size() && s[i + 1] == '%') {
      ++i;
      continue;
    }
    size_t j = i + 1;
    while (j < s.size() && (s[j] == '0' || s[j] == '-' || s[j] == '+' || s[j] == ' ')) ++j;
    while (j < s.size() && s[j] >= '0' && s[j] <= '9') ++j;
    ++n;
    if (j >= s.size() || (s[j] != 'd' && s[j] != 'i' && s[j] != 'u')) *integer = false;
    i = j;
  }
  return n;
}

std::string canonical_device(const SourceSpec& s) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(s.path, ec);
  return ec ? s.path : p.string();
}

}  // namespace

SourceSpec parse_source(const std::string& text) {
  if (text.empty()) {
    throw CameraError("an empty camera source (give /dev/videoN, N, a pattern or a file)");
  }
  SourceSpec s;
  s.text = text;
  s.path = text;
  if (all_digits(text)) {
    if (text.size() > 4 || std::stoi(text) > kMaxIndex) {
      throw CameraError("camera index " + text + " is out of range (0 to 1023)");
    }
    s.kind = SourceKind::kIndex;
    s.index = std::stoi(text);
    s.path = "/dev/video" + std::to_string(s.index);
    return s;
  }
  if (text.rfind("/dev/", 0) == 0) {
    s.kind = SourceKind::kDevice;
    return s;
  }
  bool integer = true;
  const int n = conversions(text, &integer);
  if (n == 0) {
    s.kind = SourceKind::kFile;
    return s;
  }
  if (n > 1 || !integer) {
    throw CameraError("image sequence pattern " + text +
                      ": needs exactly one integer conversion such as %04d (a literal % is %%)");
  }
  s.kind = SourceKind::kPattern;
  return s;
}

std::string sequence_file(const SourceSpec& s, int index) {
  std::vector<char> b(s.path.size() + 32);
  std::snprintf(b.data(), b.size(), s.path.c_str(), index);  // NOLINT: checked by parse_source
  return b.data();
}

bool same_device(const SourceSpec& a, const SourceSpec& b) {
  auto device = [](const SourceSpec& s) {
    return s.kind == SourceKind::kDevice || s.kind == SourceKind::kIndex;
  };
  if (!device(a) || !device(b)) return false;
  return canonical_device(a) == canonical_device(b);
}

}  // namespace shoal::camera
