# shoal_common: what the sim and the robot-side processes share (config, robot model, lens,
# frames, channels, bus). No Bullet, no OSMesa, no OpenCV.
# The version header: written now and again at every build (cmake/ShoalVersion.cmake), so it
# names the commit the binaries come from, not the one CMake last configured at.
set(SHOAL_VERSION_ARGS -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DIN=${CMAKE_CURRENT_SOURCE_DIR}/shoal/version.h.in
    -DOUT=${PROJECT_BINARY_DIR}/generated/shoal/version.h -DPROJECT_VERSION=${PROJECT_VERSION})
execute_process(COMMAND ${CMAKE_COMMAND} ${SHOAL_VERSION_ARGS}
                -P ${PROJECT_SOURCE_DIR}/cmake/ShoalVersion.cmake)
add_custom_target(shoal_version
  COMMAND ${CMAKE_COMMAND} ${SHOAL_VERSION_ARGS} -P ${PROJECT_SOURCE_DIR}/cmake/ShoalVersion.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/shoal/version.h
  COMMENT "shoal version header" VERBATIM)
configure_file(shoal/protocol.h.in ${PROJECT_BINARY_DIR}/generated/shoal/protocol.h @ONLY)
add_library(shoal_common config.cc bluebot.cc lens.cc bus.cc udpm.cc scenario.cc overrides.cc
                         convert.cc shm_images.cc cpu.cc node_protocol.cc bus_transport.cc)
add_library(shoal::common ALIAS shoal_common)
add_dependencies(shoal_common shoal_version)
target_include_directories(shoal_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(shoal_common PUBLIC shoal::lcmtypes Eigen3::Eigen yaml-cpp)
# The shared-memory frames' 64-bit sequence numbers: ARMv5TE (armel) has no 64-bit atomic
# instructions, so GCC calls libatomic for them.
include(CheckCXXSourceCompiles)
check_cxx_source_compiles("#include <atomic>
#include <cstdint>
std::atomic<int64_t> x{0};
int main() { return static_cast<int>(x.load()); }" SHOAL_ATOMIC64_INLINE)
if(NOT SHOAL_ATOMIC64_INLINE)
  target_link_libraries(shoal_common PUBLIC atomic)
endif()
# Bare profile names are also looked up in the source tree's config/profiles/.
set_source_files_properties(overrides.cc PROPERTIES
                            COMPILE_DEFINITIONS SHOAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
