#include "shoal/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace shoal {

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  std::ostringstream s;
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    s << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  } else if (has_lo) {
    s << (lo_open ? "> " : ">= ") << lo;
  } else if (has_hi) {
    s << (hi_open ? "< " : "<= ") << hi;
  } else {
    s << "a finite number";
  }
  return s.str();
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string resolve_relative(const std::string& relative_to_file, const std::string& path) {
  if (path.empty() || path[0] == '/') return path;
  const auto slash = relative_to_file.find_last_of('/');
  if (slash == std::string::npos) return path;
  return relative_to_file.substr(0, slash + 1) + path;
}

std::vector<std::string> split_key_path(const std::string& key_path) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : key_path) {
    if (c == '.' || c == '[' || c == ']') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

void KeyOrigins::add(std::vector<std::string> path, std::vector<std::string> shown,
                     std::string shown_prefix, std::string origin) {
  writes_.push_back({std::move(path), std::move(shown), std::move(shown_prefix), std::move(origin)});
}

namespace {

bool is_index(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

}  // namespace

std::string KeyOrigins::describe(const std::vector<std::string>& path,
                                 const std::string& problem) const {
  for (auto w = writes_.rbegin(); w != writes_.rend(); ++w) {
    const size_t common = std::min(w->path.size(), path.size());
    if (!std::equal(w->path.begin(), w->path.begin() + static_cast<long>(common), path.begin())) {
      continue;
    }
    // The write is at or above the key, or it wrote elements of the list the key names.
    bool match = w->path.size() <= path.size();
    if (!match) {
      match = std::all_of(w->path.begin() + static_cast<long>(common), w->path.end(), is_index);
    }
    if (!match) continue;
    std::string shown = w->shown_prefix;
    for (size_t i = 0; i < path.size(); ++i) {
      shown += (shown.empty() ? "" : ".") + (i < w->shown.size() ? w->shown[i] : path[i]);
    }
    return w->origin + ": " + (shown.empty() ? "(top level)" : shown) + ": " + problem;
  }
  return "";
}

YAML::Node ConfigNode::parse(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " +
                      e.msg);
  }
  if (!root.IsMap()) {
    throw ConfigError(name + ":1: the file must be a YAML mapping of keys to values");
  }
  return root;
}

ConfigNode ConfigNode::load_string(const std::string& text, const std::string& name) {
  return ConfigNode(parse(text, name), name, "");
}

ConfigNode ConfigNode::load_file(const std::string& path) {
  return load_string(read_text_file(path), path);
}

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string path,
                       std::shared_ptr<const KeyOrigins> origins)
    : node_(std::move(node)),
      file_(std::move(file)),
      path_(std::move(path)),
      used_(std::make_shared<std::map<std::string, bool>>()),
      origins_(std::move(origins)) {}

std::string ConfigNode::key_path(const std::string& key) const {
  if (key.empty()) return path_.empty() ? "(top level)" : path_;
  return path_.empty() ? key : path_ + "." + key;
}

int ConfigNode::line_of(const YAML::Node& n) const {
  const auto m = n.Mark();
  if (m.line >= 0) return m.line + 1;
  const auto own = node_.Mark();
  return own.line >= 0 ? own.line + 1 : 1;
}

void ConfigNode::raise(int line, const std::string& key_path, const std::string& problem) const {
  const std::string kp = key_path == "(top level)" ? "" : key_path;
  if (origins_) {
    const std::string named = origins_->describe(split_key_path(kp), problem);
    if (!named.empty()) throw ConfigError(named, kp);
  }
  throw ConfigError(file_ + ":" + std::to_string(line) + ": " + key_path + ": " + problem, kp);
}

void ConfigNode::fail(const std::string& key, const std::string& problem) const {
  const YAML::Node& self = node_;
  YAML::Node at = self;
  if (!key.empty() && self.IsMap() && self[key]) at = self[key];
  raise(line_of(at), key_path(key), problem);
}

ConfigNode& ConfigNode::operator=(const ConfigNode& other) {
  if (this == &other) return *this;
  try {
    node_.reset(other.node_);  // rebinds: no write-through, no merge of memory pools
  } catch (const YAML::InvalidNode&) {
    node_ = other.node_;  // a zombie node (never made by ConfigNode itself)
  }
  file_ = other.file_;
  path_ = other.path_;
  used_ = other.used_;
  origins_ = other.origins_;
  return *this;
}

bool ConfigNode::has(const std::string& key) const {
  const YAML::Node& self = node_;
  return self.IsMap() && self[key] && !self[key].IsNull();
}

// Returns the value at `key`, or an undefined node when it is absent or null. Reads through a
// const reference: yaml-cpp's non-const operator[] would insert the missing key.
YAML::Node ConfigNode::value(const std::string& key, bool required) {
  (*used_)[key] = true;
  const YAML::Node& self = node_;
  if (!self.IsMap() || !self[key] || self[key].IsNull()) {
    if (required) fail("", "missing required key '" + key + "'");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return self[key];
}

template <typename T>
T ConfigNode::scalar(const std::string& key, const YAML::Node& n, const char* type_name) const {
  if (!n.IsScalar()) fail(key, std::string("expected ") + type_name);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail(key, std::string("expected ") + type_name + ", got '" + n.Scalar() + "'");
  }
}

void ConfigNode::check_range(const std::string& key, const YAML::Node&, double v,
                             const Range& r) const {
  if (!std::isfinite(v) || !r.contains(v)) {
    std::ostringstream s;
    s << "value " << v << " out of range: must be " << r.describe();
    fail(key, s.str());
  }
}

void ConfigNode::get(const std::string& key, double* out, Range range) {
  const YAML::Node n = value(key, false);
  if (!n.IsDefined()) return;
  *out = scalar<double>(key, n, "a number");
  check_range(key, n, *out, range);
}

void ConfigNode::get(const std::string& key, int* out, Range range) {
  const YAML::Node n = value(key, false);
  if (!n.IsDefined()) return;
  *out = scalar<int>(key, n, "an integer");
  check_range(key, n, *out, range);
}

void ConfigNode::get(const std::string& key, int64_t* out, Range range) {
  const YAML::Node n = value(key, false);
  if (!n.IsDefined()) return;
  *out = scalar<int64_t>(key, n, "an integer");
  check_range(key, n, static_cast<double>(*out), range);
}

void ConfigNode::get(const std::string& key, bool* out) {
  const YAML::Node n = value(key, false);
  if (!n.IsDefined()) return;
  *out = scalar<bool>(key, n, "true or false");
}

void ConfigNode::get(const std::string& key, std::string* out) {
  const YAML::Node n = value(key, false);
  if (!n.IsDefined()) return;
  *out = scalar<std::string>(key, n, "a string");
}

void ConfigNode::get_enum(const std::string& key, std::string* out,
                          const std::vector<std::string>& choices) {
  get(key, out);
  for (const auto& c : choices) {
    if (*out == c) return;
  }
  std::string all;
  for (const auto& c : choices) all += (all.empty() ? "" : ", ") + c;
  fail(key, "unknown value '" + *out + "': must be one of " + all);
}

void ConfigNode::get_vector(const std::string& key, double* out, int n, Range range) {
  const YAML::Node v = value(key, false);
  if (!v.IsDefined()) return;
  if (!v.IsSequence() || static_cast<int>(v.size()) != n) {
    fail(key, "expected a list of " + std::to_string(n) + " numbers");
  }
  for (int i = 0; i < n; ++i) {
    out[i] = scalar<double>(key, v[i], "a number");
    check_range(key, v[i], out[i], range);
  }
}

void ConfigNode::get_deg(const std::string& key, double* out_rad, Range range_deg) {
  const YAML::Node n = value(key, false);
  if (!n.IsDefined()) return;
  const double deg = scalar<double>(key, n, "a number (degrees)");
  check_range(key, n, deg, range_deg);
  *out_rad = deg * M_PI / 180.0;
}

void ConfigNode::require(const std::string& key, double* out, Range range) {
  value(key, true);
  get(key, out, range);
}

void ConfigNode::require(const std::string& key, std::string* out) {
  value(key, true);
  get(key, out);
}

ConfigNode ConfigNode::child(const std::string& key, bool required) {
  const YAML::Node n = value(key, required);
  if (!n.IsDefined()) {
    return ConfigNode(YAML::Node(YAML::NodeType::Map), file_, key_path(key), origins_);
  }
  if (!n.IsMap()) fail(key, "expected a mapping of keys to values");
  return ConfigNode(n, file_, key_path(key), origins_);
}

std::vector<ConfigNode> ConfigNode::list(const std::string& key, bool required) {
  std::vector<ConfigNode> out;
  const YAML::Node n = value(key, required);
  if (!n.IsDefined()) return out;
  if (!n.IsSequence()) fail(key, "expected a list");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = key_path(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) raise(line_of(n[i]), p, "expected a mapping of keys to values");
    out.emplace_back(n[i], file_, p, origins_);
  }
  return out;
}

void ConfigNode::get_strings(const std::string& key, std::vector<std::string>* out) {
  const YAML::Node n = value(key, false);
  if (!n.IsDefined()) return;
  if (!n.IsSequence()) fail(key, "expected a list of strings");
  out->clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) {
      raise(line_of(n[i]), key_path(key) + "[" + std::to_string(i) + "]", "expected a string");
    }
    out->push_back(n[i].Scalar());
  }
}

void ConfigNode::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!used_->count(k)) {
      raise(line_of(kv.first), key_path(k), "unknown key");
    }
  }
}

}  // namespace shoal
