# Thin executables: parse flags, load config, open the bus, loop. All land in build/bin/.
add_library(shoal_app_util STATIC app_util.cc)
target_link_libraries(shoal_app_util PUBLIC shoal::common)

function(shoal_app name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE shoal_app_util ${ARGN})
endfunction()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/shoal-vision.cc)
  shoal_app(shoal-vision shoal::vision)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/shoal-controller.cc)
  shoal_app(shoal-controller shoal::controller)
endif()
if(SHOAL_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/shoal-sim.cc)
  shoal_app(shoal-sim shoal::sim)
endif()
shoal_app(shoal-run shoal::common)
if(TARGET shoal_analysis)
  shoal_app(shoal-log shoal::analysis)
  # The plotting script sits beside the binaries' tree so that shoal-log finds it.
  configure_file(${PROJECT_SOURCE_DIR}/scripts/shoal_plot.py
                 ${PROJECT_BINARY_DIR}/share/shoal/shoal_plot.py COPYONLY)
endif()
