# End-to-end tests: several processes on a private bus, each test in its own network namespace.
set(e2e ${CMAKE_CURRENT_SOURCE_DIR})
shoal_netns_test(e2e_side_by_side TIMEOUT 600 COMMAND bash ${e2e}/side_by_side.sh)
shoal_netns_test(e2e_equivalence_rendered TIMEOUT 600 COMMAND bash ${e2e}/equivalence.sh rendered)
shoal_netns_test(e2e_equivalence_analytic TIMEOUT 600 COMMAND bash ${e2e}/equivalence.sh analytic)
shoal_netns_test(e2e_kill_controller TIMEOUT 300 COMMAND bash ${e2e}/kill_controller.sh)
shoal_netns_test(e2e_replay TIMEOUT 600 COMMAND bash ${e2e}/replay.sh)
shoal_netns_test(e2e_robot_bus TIMEOUT 300 COMMAND bash ${e2e}/robot_bus.sh)
shoal_netns_test(e2e_realtime TIMEOUT 300 COMMAND bash ${e2e}/realtime.sh)
shoal_netns_test(e2e_overrides TIMEOUT 300 COMMAND bash ${e2e}/overrides.sh)
shoal_netns_test(e2e_cpu_report TIMEOUT 300 COMMAND bash ${e2e}/cpu_report.sh)
# Wall-clock sensitive: replay feeds standalone processes in real time (a controller that gets a
# depth reading before the vision's estimate of the same tick commands otherwise), realtime
# paces the physics to the clock. They failed beside the shoal-sweep studies, which keep both
# cores busy; the lock keeps those apart (test/sweep/CMakeLists.txt takes it too).
set_tests_properties(e2e_replay e2e_realtime PROPERTIES RESOURCE_LOCK shoal_wall_clock)
