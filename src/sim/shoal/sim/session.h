// An in-process run taken one perception stop at a time: the engine, and for each robot the
// vision and controller nodes it runs on board (shoal/vision/node.h, shoal/controller/node.h),
// called directly with no bus between them. Robots named external have no nodes here: at each
// stop where one is due, its caller reads its inputs (depth, the two camera images or the LED
// rays) and sets its fins before the next stop. With no external robot this is the whole of
// `shoal-sim --in-process` (run_in_process drives it); with some, it is the Python engine's
// step() (src/python/ext).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

#include "shoal/depth_t.hpp"
#include "shoal/fin_cmd_t.hpp"
#include "shoal/scenario.h"
#include "shoal/sim/engine.h"
#include "shoal/sim/run.h"

namespace shoal::sim {

class Session {
 public:
  // Logs to opt.log_path when it is set (and writes the run's info there at once). `st` gathers
  // the run's counts and stage times; it must outlive the session.
  Session(const Scenario& s, const RunOptions& opt, PerceptionMode perception,
          const std::vector<int>& external, RunStats* st);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Moves to the next stop (physics with the commands set so far); false past the end.
  bool next_stop();
  // This stop's sensors for every due robot (published to the log), our own robots' vision and
  // controller cycles and their commands, then the stop's truth. External robots due at this
  // stop are listed in external_due(), their inputs ready.
  void serve();
  // Ends the run: its summary goes to the log, which is closed. Idempotent.
  void finish();

  const std::vector<int>& external_due() const { return external_due_; }
  bool is_external(int id) const { return external_[static_cast<size_t>(id)]; }
  // An external robot's inputs at this stop: its depth message, and (followers) its LED rays
  // (analytic) or its images (rendered: Engine::image, or where image targets put them).
  const depth_t& depth(int id) const { return depth_[static_cast<size_t>(id)]; }
  // Sets an external robot's command from now to its next stop (logged on its fins channel).
  void set_fins(int id, const fin_cmd_t& m);

  Engine& engine() { return engine_; }
  const Engine& engine() const { return engine_; }
  const RunStats& stats() const { return *st_; }

 private:
  struct Robot;
  struct Log;

  Engine engine_;
  RunStats* st_;
  std::unique_ptr<Log> log_;
  std::vector<std::unique_ptr<Robot>> robots_;
  std::vector<bool> external_;
  std::vector<int> external_due_;
  std::vector<depth_t> depth_;
  bool finished_ = false;
};

}  // namespace shoal::sim
