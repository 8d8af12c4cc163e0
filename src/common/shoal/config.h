// Typed YAML loading. A ConfigNode wraps one YAML mapping together with the file it came from and
// its key path, so that every error names the file, the line and the key. Reading a key marks it
// used; finish() rejects any key that was never read (a typo is an error, not a silent default).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace shoal {

// Bad input from a config file. what() reads "FILE:LINE: KEY.PATH: problem", or "OVERRIDE:
// KEY.PATH: problem" for a key that a profile or --set wrote (see KeyOrigins).
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what, std::string key_path = "")
      : std::runtime_error(what), key_path_(std::move(key_path)) {}
  // The offending key, as ConfigNode spells it ("followers[0].controller.law"); "" when the
  // error is not about one key.
  const std::string& key_path() const { return key_path_; }

 private:
  std::string key_path_;
};

// Splits a ConfigNode key path into keys and list indices: "followers[0].law" -> followers, 0,
// law.
std::vector<std::string> split_key_path(const std::string& key_path);

// Which nodes of a tree were written by an override rather than read from its file. An error on
// such a key names the override (a profile line or a --set) instead of FILE:LINE.
class KeyOrigins {
 public:
  // `path`: the node written, as keys and decimal list indices from the tree's root; `shown`: the
  // same steps as the override spelled them (`*` kept), prefixed by `shown_prefix` ("robot" for
  // the robot model); `origin`: "--set PATH=VALUE" or "profile FILE:LINE".
  void add(std::vector<std::string> path, std::vector<std::string> shown,
           std::string shown_prefix, std::string origin);
  // "ORIGIN: SHOWN.PATH: problem" for the latest override that wrote `path`, a node above it, or
  // an element of the list at `path`; "" when none did.
  std::string describe(const std::vector<std::string>& path, const std::string& problem) const;
  bool empty() const { return writes_.empty(); }

 private:
  struct Write {
    std::vector<std::string> path, shown;
    std::string shown_prefix, origin;
  };
  std::vector<Write> writes_;
};

// A closed interval check for a numeric value; both ends optional.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // true: value must be > lo
  bool hi_open = false;  // true: value must be < hi
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity()}; }
  static Range closed(double lo, double hi) { return {lo, hi}; }
  static Range any() { return {}; }
  bool contains(double v) const;
  std::string describe() const;
};

class ConfigNode {
 public:
  // Parses a file; throws ConfigError naming the file and line on a YAML syntax error.
  static ConfigNode load_file(const std::string& path);
  // Parses text (tests, or a scenario recorded in a log); `name` stands in for the file name.
  static ConfigNode load_string(const std::string& text, const std::string& name);
  // Parses text into a YAML mapping; throws ConfigError "NAME:LINE: ..." on a syntax error or
  // when the document is not a mapping.
  static YAML::Node parse(const std::string& text, const std::string& name);

  // `origins`, when given, names the overrides that wrote parts of `node` in errors.
  ConfigNode(YAML::Node node, std::string file, std::string path,
             std::shared_ptr<const KeyOrigins> origins = nullptr);
  ConfigNode() : ConfigNode(YAML::Node(YAML::NodeType::Map), "", "") {}
  // A copy, or a ConfigNode assigned another, refers to the other's YAML node. (yaml-cpp's own
  // Node assignment writes through to the node assigned to instead, and merges the two trees'
  // memory pools, copying an index of every node of the source's tree: for swarm_50.yaml's 50
  // robots, 3.3 MB held by each process that loads the scenario.)
  ConfigNode(const ConfigNode&) = default;
  ConfigNode(ConfigNode&&) = default;
  ConfigNode& operator=(const ConfigNode& other);
  ConfigNode& operator=(ConfigNode&& other) { return *this = static_cast<const ConfigNode&>(other); }
  ~ConfigNode() = default;

  bool has(const std::string& key) const;

  // Optional scalar: leaves *out unchanged (the default) when the key is absent.
  void get(const std::string& key, double* out, Range range = Range::any());
  void get(const std::string& key, int* out, Range range = Range::any());
  void get(const std::string& key, int64_t* out, Range range = Range::any());
  void get(const std::string& key, bool* out);
  void get(const std::string& key, std::string* out);
  // A string that must be one of `choices`.
  void get_enum(const std::string& key, std::string* out, const std::vector<std::string>& choices);
  // The same into an enum: `names` pairs each word of the file with its value; *out keeps its
  // value (which must be one of them) when the key is absent.
  template <class E>
  void get_enum(const std::string& key, E* out,
                const std::vector<std::pair<std::string, E>>& names) {
    std::string word;
    std::vector<std::string> choices;
    for (const auto& [w, v] : names) {
      choices.push_back(w);
      if (v == *out && word.empty()) word = w;
    }
    get_enum(key, &word, choices);
    for (const auto& [w, v] : names) {
      if (w == word) *out = v;
    }
  }
  // A fixed-length numeric list, e.g. a position [x, y, z].
  void get_vector(const std::string& key, double* out, int n, Range range = Range::any());
  // Angles written in degrees in the file, stored in radians.
  void get_deg(const std::string& key, double* out_rad, Range range_deg = Range::any());

  // Required variants: a missing key is an error.
  void require(const std::string& key, double* out, Range range = Range::any());
  void require(const std::string& key, std::string* out);

  // A nested mapping; absent → an empty mapping (all defaults) unless required.
  ConfigNode child(const std::string& key, bool required = false);
  // A sequence of mappings.
  std::vector<ConfigNode> list(const std::string& key, bool required = false);
  // A sequence of strings; absent -> *out unchanged.
  void get_strings(const std::string& key, std::vector<std::string>* out);

  // Throws on any key of this mapping that no get/require/child/list asked for. Call once the
  // struct is filled. Children are checked by their own finish().
  void finish() const;

  // An error at this node (or at `key` within it), for cross-field validation.
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& yaml() const { return node_; }

 private:
  YAML::Node value(const std::string& key, bool required);
  std::string key_path(const std::string& key) const;
  int line_of(const YAML::Node& n) const;
  template <typename T>
  T scalar(const std::string& key, const YAML::Node& n, const char* type_name) const;
  void check_range(const std::string& key, const YAML::Node& n, double v, const Range& r) const;
  [[noreturn]] void raise(int line, const std::string& key_path, const std::string& problem) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::map<std::string, bool>> used_;
  std::shared_ptr<const KeyOrigins> origins_;
};

// Resolves `path` relative to the directory of `relative_to_file` unless it is absolute.
std::string resolve_relative(const std::string& relative_to_file, const std::string& path);
// Whole file as a string; throws ConfigError when it cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace shoal
