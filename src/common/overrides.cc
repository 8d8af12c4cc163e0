#include "shoal/overrides.h"

#include <sys/stat.h>

#include <utility>

namespace shoal {
namespace {

// Where a write happens: the concrete steps from the root, and the steps as the override
// spelled them.
struct Where {
  std::vector<std::string> path, shown;
  Where then(const std::string& concrete, const std::string& as_written) const {
    Where w = *this;
    w.path.push_back(concrete);
    w.shown.push_back(as_written);
    return w;
  }
  std::string text(const std::string& prefix) const {
    std::string s = prefix;
    for (const auto& p : shown) s += (s.empty() ? "" : ".") + p;
    return s.empty() ? "(top level)" : s;
  }
};

// What the current override is: how errors and origins name it.
struct Writer {
  std::string origin;        // "--set a=1" or "profile FILE:LINE" (line of the key at hand)
  std::string shown_prefix;  // "robot" or ""
  KeyOrigins* origins;       // nullptr: inside a node already recorded
  [[noreturn]] void fail(const Where& at, const std::string& problem) const {
    throw ConfigError(origin + ": " + at.text(shown_prefix) + ": " + problem);
  }
  void wrote(const Where& at) const {
    if (origins) origins->add(at.path, at.shown, shown_prefix, origin);
  }
};

bool parse_index(const std::string& s, int* out) {
  if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) {
    return false;
  }
  *out = std::stoi(s);
  return true;
}

// A segment that addresses list elements ("*" or an index) as a step; false for a plain key.
bool list_step(const std::string& s, PathStep* step) {
  if (s == "*") {
    step->kind = PathStep::Kind::kEvery;
    return true;
  }
  if (!parse_index(s, &step->index)) return false;
  step->kind = PathStep::Kind::kIndex;
  return true;
}

bool present(const YAML::Node& n) { return n.IsDefined() && !n.IsNull(); }

const char* kind_of(const YAML::Node& n) {
  return n.IsMap() ? "a mapping" : n.IsSequence() ? "a list" : "a scalar";
}

// Replaces or creates `parent[key]` (a mapping key) with a copy of `value`.
void put(YAML::Node parent, const std::string& key, const YAML::Node& value) {
  parent[key] = YAML::Clone(value);
}

void put(YAML::Node parent, int index, const YAML::Node& value) {
  parent[static_cast<std::size_t>(index)] = YAML::Clone(value);
}

// The list elements `step` names in `list` (a sequence).
std::vector<int> elements(const YAML::Node& list, const PathStep& step, const Where& at,
                          const Writer& w) {
  const int n = static_cast<int>(list.size());
  std::vector<int> out;
  if (step.kind == PathStep::Kind::kEvery) {
    for (int i = 0; i < n; ++i) out.push_back(i);
  } else if (step.index >= n) {
    w.fail(at.then(std::to_string(step.index), std::to_string(step.index)),
           "index " + std::to_string(step.index) + " out of range: the list has " +
               std::to_string(n) + " element" + (n == 1 ? "" : "s"));
  } else {
    out.push_back(step.index);
  }
  return out;
}

std::string step_text(const PathStep& s) {
  return s.kind == PathStep::Kind::kKey     ? s.key
         : s.kind == PathStep::Kind::kEvery ? "*"
                                            : std::to_string(s.index);
}

// Sets path[i..] below `node` (the node at `at`) to `value`.
void set_below(YAML::Node node, const std::vector<PathStep>& path, size_t i,
               const YAML::Node& value, const Where& at, const Writer& w) {
  const PathStep& step = path[i];
  const bool last = i + 1 == path.size();
  if (step.kind == PathStep::Kind::kKey) {
    if (node.IsSequence()) {
      w.fail(at, "is a list: address its elements by index or *, not '" + step.key + "'");
    }
    if (!node.IsMap()) {
      w.fail(at, "is a scalar ('" + node.Scalar() + "'): there is no '" + step.key + "' inside it");
    }
    const Where here = at.then(step.key, step.key);
    const YAML::Node& cnode = node;
    const YAML::Node existing = cnode[step.key];
    if (last) {
      put(node, step.key, value);
      w.wrote(here);
      return;
    }
    if (!present(existing)) {
      if (path[i + 1].kind != PathStep::Kind::kKey) w.fail(here, "no such list");
      // Absent mappings are created: the node written is the topmost one created.
      YAML::Node fresh(YAML::NodeType::Map);
      node[step.key] = fresh;
      w.wrote(here);
      Writer inside = w;
      inside.origins = nullptr;
      set_below(node[step.key], path, i + 1, value, here, inside);
      return;
    }
    set_below(node[step.key], path, i + 1, value, here, w);
    return;
  }
  if (!node.IsSequence()) {
    w.fail(at, std::string("is ") + kind_of(node) + ", not a list: '" + step_text(step) +
                   "' needs a list");
  }
  for (const int e : elements(node, step, at, w)) {
    const Where here = at.then(std::to_string(e), step_text(step));
    if (last) {
      put(node, e, value);
      w.wrote(here);
    } else {
      set_below(node[static_cast<std::size_t>(e)], path, i + 1, value, here, w);
    }
  }
}

std::string line_origin(const std::string& profile_file, const YAML::Node& key) {
  const int line = key.Mark().line >= 0 ? key.Mark().line + 1 : 1;
  return "profile " + profile_file + ":" + std::to_string(line);
}

void merge_value(YAML::Node parent, const std::string& key, int index, const YAML::Node& over,
                 const Where& here, const Writer& w, const std::string& profile_file);

// Merges the mapping `over` into `node` (a mapping: key by key; a list: by index or "*"), in
// the order written.
void merge(YAML::Node node, const YAML::Node& over, const Where& at, const Writer& base,
           const std::string& profile_file) {
  for (const auto& kv : over) {
    Writer w = base;
    w.origin = line_origin(profile_file, kv.first);
    if (!kv.first.IsScalar()) w.fail(at, "a key must be a scalar");
    const std::string key = kv.first.Scalar();
    if (!node.IsSequence()) {
      merge_value(node, key, -1, kv.second, at.then(key, key), w, profile_file);
      continue;
    }
    PathStep step;
    if (!list_step(key, &step)) {
      w.fail(at, "is a list: address its elements by index or \"*\", not '" + key + "'");
    }
    for (const int e : elements(node, step, at, w)) {
      merge_value(node, "", e, kv.second, at.then(std::to_string(e), key), w, profile_file);
    }
  }
}

// A mapping merges into a mapping or a list; anything else replaces (or creates) the value.
void merge_value(YAML::Node parent, const std::string& key, int index, const YAML::Node& over,
                 const Where& here, const Writer& w, const std::string& profile_file) {
  const YAML::Node& cparent = parent;
  const YAML::Node existing =
      index >= 0 ? cparent[static_cast<std::size_t>(index)] : cparent[key];
  if (over.IsMap() && present(existing) && (existing.IsMap() || existing.IsSequence())) {
    merge(index >= 0 ? parent[static_cast<std::size_t>(index)] : parent[key], over, here, w,
          profile_file);
    return;
  }
  if (index >= 0) {
    put(parent, index, over);
  } else {
    put(parent, key, over);
  }
  w.wrote(here);
}

bool file_exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::vector<PathStep> parse_path(const std::string& path) {
  if (path.empty()) throw ConfigError("empty path");
  std::vector<PathStep> out;
  size_t from = 0;
  while (true) {
    const size_t dot = path.find('.', from);
    const std::string seg = path.substr(from, dot == std::string::npos ? dot : dot - from);
    if (seg.empty()) {
      throw ConfigError(path + ": empty segment at character " + std::to_string(from + 1));
    }
    PathStep step;
    if (!list_step(seg, &step)) step.key = seg;
    out.push_back(step);
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  return out;
}

SetOverride parse_set(const std::string& arg) {
  SetOverride s;
  s.text = arg;
  const std::string origin = "--set " + arg;
  const size_t eq = arg.find('=');
  if (eq == std::string::npos) throw ConfigError(origin + ": expected PATH=VALUE");
  const std::string path = arg.substr(0, eq), value = arg.substr(eq + 1);
  try {
    s.path = parse_path(path);
  } catch (const ConfigError& e) {
    throw ConfigError(origin + ": " + e.what());
  }
  for (const PathStep& p : s.path) s.shown.push_back(step_text(p));
  if (s.path[0].kind == PathStep::Kind::kKey && s.path[0].key == "robot") {
    s.tree = ConfigTree::kRobot;
    s.path.erase(s.path.begin());
    if (s.path.empty()) throw ConfigError(origin + ": name a key of the robot model after robot.");
  }
  if (value.find_first_not_of(" \t") == std::string::npos) {
    throw ConfigError(origin + ": empty VALUE (write ~ for none)");
  }
  try {
    s.value = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": VALUE is not valid YAML: " + e.msg);
  }
  return s;
}

Profile parse_profile(const std::string& text, const std::string& file, const std::string& name) {
  Profile p;
  p.name = name;
  p.file = file;
  p.scenario = YAML::Node(YAML::NodeType::Map);
  p.robot = YAML::Node(YAML::NodeType::Map);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("profile " + file + ":" + std::to_string(e.mark.line + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  if (!present(root)) return p;  // an empty file: an empty overlay
  if (!root.IsMap()) {
    throw ConfigError("profile " + file + ":1: a profile is a mapping in the shape of a scenario");
  }
  // The overlay keeps the file's nodes (and so their lines); `description` and `robot` are taken
  // out of it.
  const YAML::Node& croot = root;
  for (const auto& kv : croot) {
    const std::string key = kv.first.Scalar();
    const std::string origin = line_origin(file, kv.first);
    if (key == "description" && !kv.second.IsScalar()) {
      throw ConfigError(origin + ": description: expected a string");
    }
    if (key == "robot" && !kv.second.IsMap()) {
      throw ConfigError(origin + ": robot: expected a mapping over the robot model");
    }
  }
  if (croot["description"]) p.description = croot["description"].Scalar();
  if (croot["robot"]) p.robot = croot["robot"];
  root.remove("description");
  root.remove("robot");
  p.scenario = root;
  return p;
}

std::string find_profile(const std::string& name_or_file, const std::string& source_dir) {
  if (name_or_file.empty()) throw ConfigError("--profile: empty name");
  if (name_or_file.find('/') != std::string::npos || ends_with(name_or_file, ".yaml")) {
    if (!file_exists(name_or_file)) {
      throw ConfigError("profile " + name_or_file + ": no such file");
    }
    return name_or_file;
  }
  const std::string rel = "config/profiles/" + name_or_file + ".yaml";
  std::vector<std::string> tried = {rel};
  if (!source_dir.empty()) tried.push_back(source_dir + "/" + rel);
  std::string all;
  for (const std::string& t : tried) {
    if (file_exists(t)) return t;
    all += (all.empty() ? "" : ", ") + t;
  }
  throw ConfigError("profile '" + name_or_file + "' not found; looked for " + all);
}

ResolvedOverrides resolve_overrides(const Overrides& o) {
  ResolvedOverrides r;
  if (!o.profile.empty()) {
    const std::string file = find_profile(o.profile, SHOAL_SOURCE_DIR);
    r.has_profile = true;
    r.profile = parse_profile(read_text_file(file), file, o.profile);
  }
  for (const std::string& s : o.sets) r.sets.push_back(parse_set(s));
  return r;
}

void apply_overrides(YAML::Node root, ConfigTree which, const ResolvedOverrides& o,
                     KeyOrigins* origins) {
  const std::string prefix = which == ConfigTree::kRobot ? "robot" : "";
  if (o.has_profile) {
    const Writer w{"profile " + o.profile.file, prefix, origins};
    merge(root, which == ConfigTree::kRobot ? o.profile.robot : o.profile.scenario, Where{}, w,
          o.profile.file);
  }
  for (const SetOverride& s : o.sets) {
    if (s.tree != which) continue;
    const Writer w{"--set " + s.text, prefix, origins};
    set_below(root, s.path, 0, s.value, Where{}, w);
  }
}

void record_applied(YAML::Node root, const ResolvedOverrides& o) {
  if (o.empty()) return;
  const YAML::Node& croot = root;
  YAML::Node applied = present(croot["applied"]) && croot["applied"].IsMap()
                           ? root["applied"]
                           : YAML::Node(YAML::NodeType::Map);
  if (o.has_profile) {
    applied["profile"] = o.profile.name;
    applied["profile_file"] = o.profile.file;
  }
  YAML::Node sets(YAML::NodeType::Sequence);
  const YAML::Node& capplied = applied;
  if (present(capplied["set"]) && capplied["set"].IsSequence()) {
    for (const auto& s : capplied["set"]) sets.push_back(s.Scalar());
  }
  for (const SetOverride& s : o.sets) sets.push_back(s.text);
  applied["set"] = sets;
  root["applied"] = applied;
}

std::string emit_yaml(const YAML::Node& root) {
  YAML::Emitter e;
  e << root;
  return std::string(e.c_str()) + "\n";
}

}  // namespace shoal
