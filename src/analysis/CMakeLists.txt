# shoal_analysis: reading logs, formation metrics, comparison, CSV, replay. Uses the vision and
# controller cores (for replay and slot definitions), never the simulator.
add_library(shoal_analysis logfile.cc metrics.cc tools.cc replay.cc)
add_library(shoal::analysis ALIAS shoal_analysis)
target_include_directories(shoal_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shoal_analysis PUBLIC shoal::common shoal::vision shoal::controller)
