// Overrides on a scenario: a profile (a YAML overlay in the shape of a scenario) and `--set
// PATH=VALUE` assignments, applied in that order on top of the scenario file (the last word
// wins). The core works on YAML trees alone; load_scenario_file(path, seed, Overrides) in
// shoal/scenario.h is the entry point that reads the files.
//
// PATH: keys and list indices separated by dots, `*` for every element of a list
// (`followers.*.controller.slot.lateral_m`, `leaders.0.start.position_m.2`); a leading `robot.`
// addresses the robot model file. Every node an override writes is recorded in a KeyOrigins, so
// that an error the typed loader raises there names the override.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "shoal/config.h"

namespace shoal {

// What the command line asked for, as given (`--profile NAME|FILE`, `--set PATH=VALUE`...).
struct Overrides {
  std::string profile;            // "" = none
  std::vector<std::string> sets;  // in command-line order
  bool empty() const { return profile.empty() && sets.empty(); }
};

// One step of a PATH.
struct PathStep {
  enum class Kind { kKey, kIndex, kEvery };
  Kind kind = Kind::kKey;
  std::string key;  // kKey
  int index = 0;    // kIndex
};

// The tree an override addresses.
enum class ConfigTree { kScenario, kRobot };

// A parsed `--set`.
struct SetOverride {
  std::string text;                          // "PATH=VALUE" as given; names it in errors
  ConfigTree tree = ConfigTree::kScenario;
  std::vector<PathStep> path;                // within `tree` (no leading `robot`)
  std::vector<std::string> shown;            // the steps as written, `robot` included
  YAML::Node value;
};

// A parsed profile.
struct Profile {
  std::string name;         // as given on the command line
  std::string file;         // where it was read
  std::string description;  // informational
  YAML::Node scenario;      // overlay on the scenario: a mapping, maybe empty
  YAML::Node robot;         // overlay on the robot model (`robot:`): a mapping, maybe empty
};

// Everything one run applies, parsed.
struct ResolvedOverrides {
  bool has_profile = false;
  Profile profile;
  std::vector<SetOverride> sets;
  bool empty() const { return !has_profile && sets.empty(); }
};

// "a.0.*.b" -> steps. Throws ConfigError "PATH: problem" on an empty path or segment.
std::vector<PathStep> parse_path(const std::string& path);
// "PATH=VALUE", VALUE a YAML scalar or flow value. Throws ConfigError "--set ARG: problem".
SetOverride parse_set(const std::string& arg);
// A profile's text; `file` names it in errors. Throws ConfigError "profile FILE:LINE: problem".
Profile parse_profile(const std::string& text, const std::string& file, const std::string& name);

// Where `--profile NAME|FILE` is read from: FILE when it contains '/' or ends in ".yaml", else
// config/profiles/NAME.yaml under the current directory, then under `source_dir`. Throws
// ConfigError naming every place searched when none exists.
std::string find_profile(const std::string& name_or_file, const std::string& source_dir);
// Finds and parses the profile, parses every --set.
ResolvedOverrides resolve_overrides(const Overrides& o);

// The core: applies the profile's part and then each --set's part for `which` to `root` (a
// mapping), in place, recording every node written in `origins`. Throws ConfigError naming the
// override on a bad path or a list index out of range.
void apply_overrides(YAML::Node root, ConfigTree which, const ResolvedOverrides& o,
                     KeyOrigins* origins);
// Adds (or extends) the informational `applied:` mapping of a merged scenario: the profile and
// the --set texts, after any already recorded there.
void record_applied(YAML::Node root, const ResolvedOverrides& o);

// A tree as YAML text (block style, flow sequences and mappings kept as written).
std::string emit_yaml(const YAML::Node& root);

}  // namespace shoal
