# The Python package `shoal`, assembled in build/python/shoal/: every .py under shoal/ here (the
# subpackages too, found anew at each build), lcm-gen's message types (lcmtypes/), shoal.protocol
# (configured below) and the compiled extension (src/python/ext/). build/venv has build/python on
# its path (scripts/install-venv.sh); build/bin/shoal-sweep and shoal-view put it on PYTHONPATH.
# Files in build/python that these rules did not write are left alone, never removed.
set(py_src ${CMAKE_CURRENT_SOURCE_DIR})
set(py_dir ${PROJECT_BINARY_DIR}/python)
file(GLOB_RECURSE py_modules CONFIGURE_DEPENDS RELATIVE ${py_src} ${py_src}/shoal/*.py)
list(REMOVE_ITEM py_modules shoal/__init__.py)
set(py_out "")
foreach(m ${py_modules})
  add_custom_command(
    OUTPUT ${py_dir}/${m}
    COMMAND ${CMAKE_COMMAND} -E copy ${py_src}/${m} ${py_dir}/${m}
    DEPENDS ${py_src}/${m}
    COMMENT "build/python/${m}")
  list(APPEND py_out ${py_dir}/${m})
endforeach()

# shoal/__init__.py: lcm-gen writes one into build/python/shoal/ (and, run again, appends the types
# it lacks to the one it finds there). Ours replaces it after every lcm-gen run, once it is seen to
# re-export every type lcm-gen's lists (install_init.cmake). The stamp is this rule's output, since
# the file itself is lcm-gen's.
set(init_stamp ${CMAKE_CURRENT_BINARY_DIR}/shoal_init.stamp)
add_custom_command(
  OUTPUT ${init_stamp}
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${py_src}/shoal/__init__.py -DTARGET=${py_dir}/shoal/__init__.py
          -P ${py_src}/install_init.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${init_stamp}
  DEPENDS ${py_src}/shoal/__init__.py ${py_src}/install_init.cmake ${py_dir}/shoal/__init__.py
  COMMENT "build/python/shoal/__init__.py")

# shoal.protocol: the protocol's constants from cmake/ShoalProtocol.cmake, as in shoal/protocol.h.
configure_file(shoal/protocol.py.in ${py_dir}/shoal/protocol.py @ONLY)
# shoal._build: the source tree (scenarios, profiles) and the programs of this build.
configure_file(shoal/_build.py.in ${py_dir}/shoal/_build.py @ONLY)
# The wheel's metadata, with the project's version: `pip wheel build/python` (pyproject.toml).
configure_file(pyproject.toml ${py_dir}/pyproject.toml @ONLY)
configure_file(setup.py ${py_dir}/setup.py COPYONLY)
# setuptools' working files (setup.cfg), out of build/python, which is on the venv's path.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/wheel)
file(CONFIGURE OUTPUT ${py_dir}/setup.cfg CONTENT
     "# Written by src/python/CMakeLists.txt: setuptools' working files outside build/python.
[build]
build_base = ${CMAKE_CURRENT_BINARY_DIR}/wheel/build
[egg_info]
egg_base = ${CMAKE_CURRENT_BINARY_DIR}/wheel
")

add_custom_target(shoal_python ALL DEPENDS ${py_out} ${init_stamp})
add_dependencies(shoal_python shoal_lcmtypes_gen)
