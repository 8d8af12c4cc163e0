# End-to-end tests: several processes on a private bus, each test in its own network namespace.
set(e2e ${CMAKE_CURRENT_SOURCE_DIR})
shoal_netns_test(e2e_side_by_side TIMEOUT 600 COMMAND bash ${e2e}/side_by_side.sh)
shoal_netns_test(e2e_equivalence_rendered TIMEOUT 600 COMMAND bash ${e2e}/equivalence.sh rendered)
shoal_netns_test(e2e_equivalence_analytic TIMEOUT 600 COMMAND bash ${e2e}/equivalence.sh analytic)
shoal_netns_test(e2e_kill_controller TIMEOUT 300 COMMAND bash ${e2e}/kill_controller.sh)
shoal_netns_test(e2e_replay TIMEOUT 600 COMMAND bash ${e2e}/replay.sh)
shoal_netns_test(e2e_robot_bus TIMEOUT 300 COMMAND bash ${e2e}/robot_bus.sh)
shoal_netns_test(e2e_realtime TIMEOUT 300 COMMAND bash ${e2e}/realtime.sh)
