# The Python package `shoal` in build/python: lcm-gen's message types (lcmtypes/) and the modules
# here (shoal.node: the robot side of the bus protocol). Run with build/venv/bin/python3, which
# has LCM's Python wheel (scripts/install-venv.sh).
set(py_modules shoal/node.py)
set(py_out "")
foreach(m ${py_modules})
  set(out ${PROJECT_BINARY_DIR}/python/${m})
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${m} ${out}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${m}
    COMMENT "build/python/${m}")
  list(APPEND py_out ${out})
endforeach()
# shoal.protocol: the protocol's constants from cmake/ShoalProtocol.cmake, as in shoal/protocol.h.
configure_file(shoal/protocol.py.in ${PROJECT_BINARY_DIR}/python/shoal/protocol.py @ONLY)
add_custom_target(shoal_python ALL DEPENDS ${py_out} shoal_lcmtypes_gen)
