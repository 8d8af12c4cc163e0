# shoal.sim: the in-process engine as a Python extension (pybind11, Debian's pybind11-dev), built
# into build/python/shoal/ beside the package's modules, for Debian's python3 (build/venv's base).
find_program(SHOAL_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SHOAL_PYTHON3)
  find_program(SHOAL_PYTHON3 python3 REQUIRED)
endif()
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${SHOAL_PYTHON3})
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(shoal_sim_python MODULE module.cc)
set_target_properties(shoal_sim_python PROPERTIES
  OUTPUT_NAME sim
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/shoal)
target_link_libraries(shoal_sim_python PRIVATE shoal::sim)
