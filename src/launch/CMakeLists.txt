# shoal_launch: starting a run's processes and watching them (shoal-run, and any launcher of
# robot-side programs): the supervisor, the private network namespace, the run report the sim
# writes and the loop notices it exchanges with its launcher. Depends on shoal::common only.
add_library(shoal_launch supervisor.cc netns.cc run_report.cc loop_channel.cc robot_processes.cc
                         robot_binaries.cc robot_config.cc)
add_library(shoal::launch ALIAS shoal_launch)
target_include_directories(shoal_launch PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(shoal_launch PUBLIC shoal::common)
