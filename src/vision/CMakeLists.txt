# shoal_vision: camera images -> leader estimates (issue 5). Runs on the robot, so it depends on
# shoal_common only (no Bullet, no OSMesa, nothing from src/sim/). OpenCV is linked privately for
# the reference blob pass (blobs_opencv.cc), which tests and the benchmark compare against.
add_library(shoal_vision blobs.cc blobs_opencv.cc vision.cc pitch_order.cc params.cc cycle.cc
            blobs_message.cc node.cc)
add_library(shoal::vision ALIAS shoal_vision)
target_include_directories(shoal_vision PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(shoal_vision PUBLIC shoal::common PRIVATE ShoalOpenCV::opencv)
