# A run's own process (status.json's child_pid), for the sweep tests that kill runs: sourced after
# lib.sh. A pid is taken only once the status names one (an integer) and /proc shows that process
# running the expected program; "gone" then means gone, never "no pid to look at".
# cmdline_of PID: its command line, words joined by spaces (empty for a zombie or no process)
cmdline_of() { tr '\0' ' ' 2>/dev/null </proc/"$1"/cmdline | sed 's/ $//' || true; }
# runs_program PID PROGRAM: PID is alive and its command line is PROGRAM
runs_program() { [[ $(cmdline_of "$1") == "$2" ]]; }
# run_child DIR RUN_GLOB PROGRAM: the pid of that run's process, once child_pid in its status is
# an integer and the process runs PROGRAM; fails after 30 s with what it saw.
run_child() {
  local pid='' seen='' until=$((SECONDS + 30))
  while ((SECONDS < until)); do
    pid=$(status_of "$1" "$2" child_pid 2>/dev/null || true)
    if [[ $pid =~ ^[0-9]+$ ]]; then
      seen=$(cmdline_of "$pid")
      if [[ $seen == "$3" ]]; then
        echo "$pid"
        return 0
      fi
    fi
    sleep 0.1
  done
  fail "run $2: no process running '$3' named by its status after 30 s" \
    "(child_pid ${pid:-absent}${seen:+, whose command line is '$seen'})"
}
# gone_within PID PROGRAM WHAT: waits up to 5 s for that process to end; fails naming WHAT.
gone_within() {
  local until=$((SECONDS + 5))
  while ((SECONDS < until)); do runs_program "$1" "$2" || return 0; sleep 0.1; done
  runs_program "$1" "$2" || return 0
  fail "$3: the run's process $1 ($2) lives on"
}
