# Bring your own controller: shoal.node, processes of one's own in shoal-run, the Python follower.
# The Python parts run with build/venv/bin/python3 (LCM's wheel; make venv, scripts/install-venv.sh).
set(byo ${CMAKE_CURRENT_SOURCE_DIR})
set(venv_python ${PROJECT_BINARY_DIR}/venv/bin/python3)
add_test(NAME byo_node COMMAND ${venv_python} ${byo}/node_test.py WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(byo_node PROPERTIES LABELS "byo")
shoal_netns_test(byo_faults TIMEOUT 300 COMMAND bash ${byo}/faults.sh)
shoal_netns_test(byo_own_vision TIMEOUT 300 COMMAND bash ${byo}/own_vision.sh)
set_tests_properties(byo_faults byo_own_vision PROPERTIES LABELS "multiprocess;byo")
# The Python follower's commands against shoal-controller's for the same inputs (to 1e-9 Hz).
add_test(NAME byo_controller_parity
         COMMAND ${venv_python} ${byo}/controller_parity.py --bin ${PROJECT_BINARY_DIR}/bin
                 --python-path ${PROJECT_BINARY_DIR}/python
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(byo_controller_parity PROPERTIES LABELS "byo" TIMEOUT 300)
shoal_netns_test(byo_python_follower TIMEOUT 600 COMMAND bash ${byo}/python_follower.sh)
set_tests_properties(byo_python_follower PROPERTIES LABELS "multiprocess;byo")
shoal_netns_test(byo_python_rejoin TIMEOUT 300 COMMAND bash ${byo}/python_rejoin.sh)
set_tests_properties(byo_python_rejoin PROPERTIES LABELS "multiprocess;byo")
