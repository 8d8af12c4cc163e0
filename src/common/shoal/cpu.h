// CPU clocks: this process's, another process's on this host, and the cores this process may
// run on. What a run reports about where its CPU time went.
#pragma once

#include <sys/resource.h>
#include <sys/types.h>

#include <optional>

namespace shoal {

// CPU time this process has used so far, all its threads (CLOCK_PROCESS_CPUTIME_ID), s.
double process_cpu_s();

// CPU time process `pid` has used so far (its process CPU clock), s; empty when it cannot be
// read (no such process, or one that has exited).
std::optional<double> process_cpu_s(pid_t pid);

// CPU time of process `pid` and of every process under it, running or already reaped by its
// parent (what wait4 will report for `pid`, but so far), s; empty when `pid` cannot be read.
// A command run by `sh -c` is a child of the shell: this counts it.
std::optional<double> process_tree_cpu_s(pid_t pid);

// CPU time of a child reaped with wait4, itself and the children it reaped (ru_utime + ru_stime), s.
double rusage_cpu_s(const ::rusage& ru);

// The CPUs this process may run on (its affinity mask).
int usable_cores();

}  // namespace shoal
