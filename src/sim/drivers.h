// The drivers behind run_scenario (shoal/sim/run.h): in process, the robot-side cores called
// directly (in_process_driver.cc); over LCM, in lockstep or real time with the robot-side
// processes running separately (bus_drivers.cc). Internal to shoal_sim.
#pragma once

#include <functional>
#include <string>

#include "shoal/scenario.h"
#include "shoal/sim/engine.h"
#include "shoal/sim/run.h"

namespace shoal::sim {

// `at_end`, when given, sees the engine after the last stop (snapshots).
RunStats run_in_process(const Scenario& s, const RunOptions& opt, PerceptionMode perception,
                        const std::function<void(Engine&)>& at_end = nullptr);

// opt.mode lockstep or realtime.
RunStats run_on_bus(const Scenario& s, const RunOptions& opt, PerceptionMode perception);

}  // namespace shoal::sim
