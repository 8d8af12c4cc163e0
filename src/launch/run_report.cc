#include "shoal/launch/run_report.h"

#include <yaml-cpp/yaml.h>

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "shoal/json.h"

namespace shoal::launch {
namespace {

constexpr int kFormat = 1;

std::string strings(const std::vector<std::string>& v) {
  std::string o = "[";
  for (size_t i = 0; i < v.size(); ++i) o += (i ? ", " : "") + json_string(v[i]);
  return o + "]";
}

template <class Map, class Fmt>
std::string object(const Map& m, Fmt fmt) {
  std::string o = "{";
  bool first = true;
  for (const auto& [k, v] : m) {
    o += (first ? "" : ", ") + json_string(k) + ": " + fmt(v);
    first = false;
  }
  return o + "}";
}

}  // namespace

std::string to_json(const RunReport& r) {
  std::ostringstream o;
  auto count = [](uint64_t v) { return std::to_string(v); };
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016" PRIx64, r.final_hash);
  o << "{\n  \"format\": " << kFormat << ",\n"
    << "  \"error\": " << json_string(r.error) << ",\n"
    << "  \"interrupted\": " << (r.interrupted ? "true" : "false") << ",\n"
    << "  \"events\": " << strings(r.events) << ",\n"
    << "  \"failed\": " << strings(r.failed) << ",\n"
    << "  \"sim_time_s\": " << json_number(r.sim_time_s) << ",\n"
    << "  \"loop_wall_s\": " << json_number(r.loop_wall_s) << ",\n"
    << "  \"loop_cpu_s\": " << json_number(r.loop_cpu_s) << ",\n"
    << "  \"real_time_factor\": " << json_number(r.real_time_factor) << ",\n"
    << "  \"ticks\": " << r.ticks << ", \"sent\": " << r.sent << ", \"received\": " << r.received
    << ", \"dropped\": " << r.dropped << ", \"late\": " << r.late << ", \"missing\": " << r.missing
    << ", \"stale\": " << r.stale << ", \"clamped\": " << r.clamped << ",\n"
    << "  \"stage_s\": " << object(r.stage_s, json_number) << ",\n"
    << "  \"cycles\": " << object(r.cycles, count) << ",\n"
    << "  \"final_hash\": \"" << hash << "\",\n"
    << "  \"drain\": ";
  if (r.has_drain) {
    o << "{\"s\": " << json_number(r.drain_s) << ", \"end\": " << json_string(r.drain_end) << "}";
  } else {
    o << "null";
  }
  o << "\n}\n";
  return o.str();
}

bool write_run_report(const std::string& path, const RunReport& r) {
  std::ofstream out(path);
  out << to_json(r);
  if (!out) {
    std::fprintf(stderr, "cannot write the run report %s\n", path.c_str());
    return false;
  }
  return true;
}

RunReport read_run_report(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the run report " + path);
  std::stringstream text;
  text << in.rdbuf();
  RunReport r;
  try {
    const YAML::Node n = YAML::Load(text.str());
    if (!n.IsMap()) throw std::runtime_error("not a JSON object");
    if (!n["format"] || n["format"].as<int>() != kFormat) {
      throw std::runtime_error("not a run report of format " + std::to_string(kFormat));
    }
    r.error = n["error"].as<std::string>("");
    r.interrupted = n["interrupted"].as<bool>(false);
    for (const auto& e : n["events"]) r.events.push_back(e.as<std::string>());
    for (const auto& e : n["failed"]) r.failed.push_back(e.as<std::string>());
    r.sim_time_s = n["sim_time_s"].as<double>(0.0);
    r.loop_wall_s = n["loop_wall_s"].as<double>(0.0);
    r.loop_cpu_s = n["loop_cpu_s"].as<double>(0.0);
    r.real_time_factor = n["real_time_factor"].as<double>(0.0);
    r.ticks = n["ticks"].as<int64_t>(0);
    for (auto [key, out] : {std::pair{"sent", &r.sent}, std::pair{"received", &r.received},
                            std::pair{"dropped", &r.dropped}, std::pair{"late", &r.late},
                            std::pair{"missing", &r.missing}, std::pair{"stale", &r.stale},
                            std::pair{"clamped", &r.clamped}}) {
      *out = n[key].as<uint64_t>(0);
    }
    for (const auto& kv : n["stage_s"]) r.stage_s[kv.first.as<std::string>()] = kv.second.as<double>();
    for (const auto& kv : n["cycles"]) r.cycles[kv.first.as<std::string>()] = kv.second.as<uint64_t>();
    r.final_hash = std::stoull(n["final_hash"].as<std::string>("0"), nullptr, 16);
    const YAML::Node d = n["drain"];
    if (d && d.IsMap()) {
      r.has_drain = true;
      r.drain_s = d["s"].as<double>();
      r.drain_end = d["end"].as<std::string>();
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return r;
}

}  // namespace shoal::launch
