# shoal-view: the conversion, a real browser (Debian's chromium, headless) and the live viewer.
# The Python parts run with build/venv/bin/python3 (Rerun's and LCM's wheels; make venv).
set(view ${CMAKE_CURRENT_SOURCE_DIR})
set(venv_python ${PROJECT_BINARY_DIR}/venv/bin/python3)
add_test(NAME view_convert COMMAND ${venv_python} ${view}/convert_test.py --bin ${PROJECT_BINARY_DIR}/bin
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# The screenshot is kept as the test's artefact.
add_test(NAME view_browser
         COMMAND ${venv_python} ${view}/browser_test.py --bin ${PROJECT_BINARY_DIR}/bin
                 --artifact ${PROJECT_BINARY_DIR}/test-artifacts/viewer_hexagon.png
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(view_convert view_browser PROPERTIES LABELS "view" TIMEOUT 600)
shoal_netns_test(view_live TIMEOUT 600 COMMAND bash ${view}/live_test.sh)
set_tests_properties(view_live PROPERTIES LABELS "multiprocess;view")
# Real time is wall-clock sensitive (test/e2e/CMakeLists.txt).
set_tests_properties(view_live PROPERTIES RESOURCE_LOCK shoal_wall_clock)
