# Cross builds only: the robot programs just built, run under qemu-user in lockstep with the
# host's simulator (SHOAL_HOST_BIN, the host build's bin/: `make robot ARCH=...` builds it
# first). aarch64 gives the host's bits (README, "Determinism across architectures"); 32-bit
# ARM's libm does not, so armel is held to the formation figures.
set(SHOAL_HOST_BIN "${PROJECT_SOURCE_DIR}/build/bin" CACHE PATH
    "The host build's bin/ (shoal-sim, shoal-run, shoal-log) for the in-the-loop tests")
if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  set(mode same-bits)
else()
  set(mode figures)
endif()
foreach(run "5_2_hexagon;60" "5_1_outside_tanh;500")
  list(GET run 0 scenario)
  list(GET run 1 duration)
  add_test(NAME robot_loop_${scenario}
           COMMAND ${SHOAL_HOST_BIN}/shoal-netns bash ${CMAKE_CURRENT_SOURCE_DIR}/cross_loop.sh
                   ${SHOAL_HOST_BIN} ${PROJECT_BINARY_DIR}/bin ${mode}
                   config/scenarios/${scenario}.yaml ${duration}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(robot_loop_${scenario} PROPERTIES LABELS "multiprocess" TIMEOUT 900
                       RUN_SERIAL TRUE)
endforeach()
# The package: built from this build, installed into a bare Debian 12 root of this architecture,
# and its programs in the loop from there (arm64; needs root for binfmt_misc and chroot).
if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  add_test(NAME robot_deb_install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_install.sh
                   ${SHOAL_HOST_BIN} ${PROJECT_BINARY_DIR} arm64
                   config/scenarios/5_1_outside_tanh.yaml 100
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(robot_deb_install PROPERTIES LABELS "multiprocess" TIMEOUT 1500
                       RUN_SERIAL TRUE)
endif()
