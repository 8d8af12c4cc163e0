# The Python package's pytest suites (src/python/shoal): every test/python/*_test.py is one ctest,
# python_<name>, label python, run by build/venv's python3 (LCM's wheel, Gymnasium, PettingZoo)
# with the build tree's package (build/python) on its path. SHOAL_BIN_DIR names the build's
# programs, SHOAL_SOURCE_DIR the source tree (scenarios, config).
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.py)
foreach(t ${python_tests})
  get_filename_component(name ${t} NAME_WE)
  string(REGEX REPLACE "_test$" "" name ${name})
  add_test(NAME python_${name}
           COMMAND ${PROJECT_BINARY_DIR}/venv/bin/python3 -B -m pytest -q -p no:cacheprovider ${t}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_${name} PROPERTIES
    LABELS python TIMEOUT 600
    ENVIRONMENT "SHOAL_BIN_DIR=${PROJECT_BINARY_DIR}/bin;SHOAL_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endforeach()
# shoal-fit's recovery over five seeded perturbations: some 5 x 30-50 s of fitting on 2 cores.
if(TEST python_fit)
  set_tests_properties(python_fit PROPERTIES TIMEOUT 1800)
endif()
