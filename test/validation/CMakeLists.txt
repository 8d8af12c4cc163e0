# The validation scripts (scripts/validate.py, shoal.validation.formation from this build's
# package, build/python): Debian's python3 with numpy, scipy and matplotlib (the pyenv shims that
# may come first on PATH lack them).
find_program(SHOAL_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SHOAL_PYTHON3)
  find_program(SHOAL_PYTHON3 python3 REQUIRED)
endif()
set(validation ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME validation_formation
         COMMAND ${SHOAL_PYTHON3} ${validation}/formation_test.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME validation_check_bounds
         COMMAND ${SHOAL_PYTHON3} ${validation}/check_test.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(validation_formation validation_check_bounds PROPERTIES TIMEOUT 60
                     ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
if(SHOAL_BUILD_SIM)
  # A reduced validation run: shoal's (b) column against the reference data, the tanh followers,
  # the two reductions and the reference files, within validate.py --check's bounds.
  add_test(NAME validation_check
           COMMAND bash ${validation}/check.sh ${SHOAL_PYTHON3} ${PROJECT_BINARY_DIR}/bin
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(validation_check PROPERTIES TIMEOUT 300 LABELS "validation"
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
  # The rendered hexagon on the seeds nearest the edge (issue 34): slots hold, contacts <= 2 s.
  add_test(NAME validation_hexagon_guard
           COMMAND ${SHOAL_PYTHON3} ${validation}/hexagon_guard.py ${PROJECT_BINARY_DIR}/bin
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(validation_hexagon_guard PROPERTIES TIMEOUT 600 LABELS "validation"
                       PROCESSORS 2 ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()
