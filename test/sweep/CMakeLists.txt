# shoal-sweep: unit tests of its sweep files (Python), then studies end to end on the local
# backend and on a real single-node Slurm (slurm_cluster.sh starts munged, slurmctld and slurmd
# in a private network namespace and stops them by pid).
set(sweep ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME sweep_spec COMMAND ${SHOAL_PYTHON3} ${sweep}/spec_test.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_spec PROPERTIES TIMEOUT 60 LABELS "sweep"
                     ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
if(SHOAL_BUILD_SIM)
  foreach(t malformed resume)
    add_test(NAME sweep_${t} COMMAND bash ${sweep}/${t}.sh WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(sweep_${t} PROPERTIES TIMEOUT 120 LABELS "sweep"
                         ENVIRONMENT "SHOAL_BIN=${PROJECT_BINARY_DIR}/bin"
                         RESOURCE_LOCK shoal_wall_clock)
  endforeach()
  # Lockstep runs inside: a private network namespace.
  shoal_netns_test(sweep_local TIMEOUT 180 COMMAND bash ${sweep}/local.sh)
  set_property(TEST sweep_local APPEND PROPERTY LABELS "sweep")
  # The studies keep both cores busy: not beside the wall-clock sensitive e2e tests.
  set_tests_properties(sweep_local PROPERTIES RESOURCE_LOCK shoal_wall_clock)
  foreach(t slurm slurm_faults)
    add_test(NAME sweep_${t} COMMAND bash ${sweep}/slurm_cluster.sh bash ${sweep}/${t}.sh
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(sweep_${t} PROPERTIES TIMEOUT 300 LABELS "sweep;slurm"
                         ENVIRONMENT "SHOAL_BIN=${PROJECT_BINARY_DIR}/bin"
                         RESOURCE_LOCK shoal_wall_clock)
  endforeach()
endif()
