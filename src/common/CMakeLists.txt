# shoal_common: what the sim and the robot-side processes share (config, robot model, lens,
# frames, channels, bus). No Bullet, no OSMesa, no OpenCV.
configure_file(shoal/version.h.in ${PROJECT_BINARY_DIR}/generated/shoal/version.h @ONLY)
add_library(shoal_common config.cc bluebot.cc lens.cc bus.cc scenario.cc convert.cc)
add_library(shoal::common ALIAS shoal_common)
target_include_directories(shoal_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                               ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(shoal_common PUBLIC shoal::lcmtypes Eigen3::Eigen yaml-cpp)
