# Thin executables: parse flags, load config, open the bus, loop. All land in build/bin/.
add_library(shoal_app_util STATIC app_util.cc)
target_link_libraries(shoal_app_util PUBLIC shoal::common)

function(shoal_app name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE shoal_app_util ${ARGN})
endfunction()

shoal_app(shoal-vision shoal::vision)
shoal_app(shoal-controller shoal::controller)
shoal_app(shoal-run shoal::common)
shoal_app(shoal-log shoal::analysis)
# The plotting script sits in the build tree's share/ so that shoal-log finds it beside bin/.
configure_file(${PROJECT_SOURCE_DIR}/scripts/shoal_plot.py
               ${PROJECT_BINARY_DIR}/share/shoal/shoal_plot.py COPYONLY)
if(SHOAL_BUILD_SIM)
  shoal_app(shoal-sim shoal::sim)
endif()
