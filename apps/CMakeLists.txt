# Thin executables: parse flags, load config, open the bus, loop. All land in build/bin/.
add_library(shoal_app_util STATIC app_util.cc)
target_link_libraries(shoal_app_util PUBLIC shoal::common)

function(shoal_app name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE shoal_app_util ${ARGN})
endfunction()

shoal_app(shoal-vision shoal::vision)
shoal_app(shoal-controller shoal::controller)
# The robot's cameras onto its camera bus (V4L2, image sequences, video files: OpenCV videoio).
shoal_app(shoal-camera shoal::camera)
shoal_app(shoal-run shoal::launch)
# One robot's camera, vision and controller on board (the systemd unit shoal-robot@ID.service).
shoal_app(shoal-robot shoal::launch)
# The private network namespace the tests and the sweep runner run their processes in.
shoal_app(shoal-netns shoal::launch)
shoal_app(shoal-log shoal::analysis)
# The plotting script sits in the build tree's share/ so that shoal-log finds it beside bin/.
configure_file(${PROJECT_SOURCE_DIR}/scripts/shoal_plot.py
               ${PROJECT_BINARY_DIR}/share/shoal/shoal_plot.py COPYONLY)
if(SHOAL_BUILD_SIM)
  shoal_app(shoal-sim shoal::sim shoal::launch)
endif()
# shoal-sweep: shoal.sweep (src/python/shoal/sweep/, built into build/python) run by Debian's
# python3 (numpy, matplotlib, yaml), not whatever python3 comes first on PATH.
find_program(SHOAL_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SHOAL_PYTHON3)
  find_program(SHOAL_PYTHON3 python3 REQUIRED)
endif()
configure_file(${PROJECT_SOURCE_DIR}/scripts/shoal-sweep.in ${PROJECT_BINARY_DIR}/bin/shoal-sweep
               @ONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
               GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
# shoal-view: the viewer, shoal.view (src/python/shoal/view/), run by the project's venv
# (build/venv: LCM's and Rerun's wheels, scripts/install-venv.sh).
configure_file(${PROJECT_SOURCE_DIR}/scripts/shoal-view.in ${PROJECT_BINARY_DIR}/bin/shoal-view
               @ONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
               GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
# shoal-fit: the robot model fitted to a lab's tracked runs, shoal.fit (src/python/shoal/fit/), in
# the venv like shoal-view; it simulates with the in-process engine (shoal.sim), so only with the
# simulator.
if(SHOAL_BUILD_SIM)
  configure_file(${PROJECT_SOURCE_DIR}/scripts/shoal-fit.in ${PROJECT_BINARY_DIR}/bin/shoal-fit
                 @ONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
                 GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endif()
