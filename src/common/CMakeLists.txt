# shoal_common: what the sim and the robot-side processes share (config, robot model, lens,
# frames, channels, bus). No Bullet, no OSMesa, no OpenCV.
configure_file(shoal/version.h.in ${PROJECT_BINARY_DIR}/generated/shoal/version.h @ONLY)
add_library(shoal_common config.cc bluebot.cc lens.cc bus.cc scenario.cc overrides.cc
                         convert.cc)
add_library(shoal::common ALIAS shoal_common)
target_include_directories(shoal_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(shoal_common PUBLIC shoal::lcmtypes Eigen3::Eigen yaml-cpp)
# Bare profile names are also looked up in the source tree's config/profiles/.
set_source_files_properties(overrides.cc PROPERTIES
                            COMPILE_DEFINITIONS SHOAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
