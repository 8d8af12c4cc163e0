// Writing JSON by hand, the little shoal needs: strings escaped, numbers in full precision.
// (Reading: yaml-cpp parses the JSON shoal writes.)
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace shoal {

// `s` as the inside of a JSON string: quotes, backslashes and control characters escaped.
inline std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (c == '\n') {
      o += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else {
      o += c;
    }
  }
  return o;
}

inline std::string json_string(const std::string& s) { return "\"" + json_escape(s) + "\""; }

// A number that reads back to the same double; null for NaN and infinities (JSON has neither).
inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace shoal
