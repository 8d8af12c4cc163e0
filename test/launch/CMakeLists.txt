shoal_test(launch_supervisor_test supervisor_test.cc LIBS shoal::launch)
shoal_test(launch_run_report_test run_report_test.cc LIBS shoal::launch)
add_test(NAME launch_netns COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh
         ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(launch_netns PROPERTIES TIMEOUT 60 ENVIRONMENT "${SHOAL_EMULATOR_ENV}")
if(NOT CMAKE_CROSSCOMPILING)
  # shoal-robot starts the robot's programs by their paths: natively here (a cross build's ARM
  # children would need binfmt_misc).
  shoal_netns_test(launch_robot TIMEOUT 120 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/robot_test.sh
                   ${PROJECT_BINARY_DIR}/bin)
endif()
