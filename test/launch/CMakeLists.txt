shoal_test(launch_supervisor_test supervisor_test.cc LIBS shoal::launch)
shoal_test(launch_run_report_test run_report_test.cc LIBS shoal::launch)
add_test(NAME launch_netns COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh
         ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(launch_netns PROPERTIES TIMEOUT 60)
