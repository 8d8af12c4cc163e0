# shoal_controller: the leader and follower control laws (pure core) and the input pairing the
# process shell uses. Depends on shoal::common only: no Bullet, OSMesa, OpenCV or simulator, so
# it builds and runs on the robot.
add_library(shoal_controller controller.cc laws.cc params.cc lockstep.cc node.cc)
add_library(shoal::controller ALIAS shoal_controller)
target_include_directories(shoal_controller PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(shoal_controller PUBLIC shoal::common)
