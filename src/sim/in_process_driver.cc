// In process: the engine runs each robot's vision and controller nodes directly, one robot at
// a time, with no bus between them (Session, shoal/sim/session.h), stop after stop to the end.
#include "drivers.h"

#include "shoal/sim/session.h"

#include "driver_util.h"

namespace shoal::sim {

RunStats run_in_process(const Scenario& s, const RunOptions& opt, PerceptionMode perception,
                        const std::function<void(Engine&)>& at_end) {
  RunStats st;
  Session ss(s, opt, perception, {}, &st);
  Progress progress(opt.progress, s.duration_s);
  const LoopClock loop(opt);
  while (ss.next_stop()) {
    if (opt.should_stop && opt.should_stop()) {
      st.interrupted = true;
      break;
    }
    ss.serve();
    progress.update(static_cast<double>(ss.engine().time_us()) * 1e-6);
  }
  st.sim_time_s = static_cast<double>(ss.engine().time_us()) * 1e-6;
  loop.finish(&st);
  ss.finish();
  if (at_end) at_end(ss.engine());
  return st;
}

}  // namespace shoal::sim
