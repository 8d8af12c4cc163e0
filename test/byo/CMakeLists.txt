# Bring your own controller: shoal.node, processes of one's own in shoal-run, the Python follower.
# The Python parts run with build/venv/bin/python3 (LCM's wheel; make venv, scripts/install-venv.sh).
set(byo ${CMAKE_CURRENT_SOURCE_DIR})
set(venv_python ${PROJECT_BINARY_DIR}/venv/bin/python3)
add_test(NAME byo_node COMMAND ${venv_python} ${byo}/node_test.py WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(byo_node PROPERTIES LABELS "byo")
shoal_netns_test(byo_faults TIMEOUT 300 COMMAND bash ${byo}/faults.sh)
shoal_netns_test(byo_own_vision TIMEOUT 300 COMMAND bash ${byo}/own_vision.sh)
set_tests_properties(byo_faults byo_own_vision PROPERTIES LABELS "multiprocess;byo")
