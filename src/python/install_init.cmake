# cmake -DSOURCE=src/python/shoal/__init__.py -DTARGET=build/python/shoal/__init__.py -P this:
# TARGET is lcm-gen's __init__.py (or ours with the lines lcm-gen appended to it); SOURCE replaces
# it if it re-exports every message type TARGET does, so that a type added to lcmtypes/ is not lost.
cmake_minimum_required(VERSION 3.25)
file(STRINGS ${TARGET} generated REGEX "^from \\.[a-z0-9_]+ import [a-z0-9_]+$")
file(STRINGS ${SOURCE} ours REGEX "^from \\.[a-z0-9_]+ import [a-z0-9_]+$")
set(missing "")
foreach(line ${generated})
  if(NOT line IN_LIST ours)
    string(APPEND missing "\n  ${line}")
  endif()
endforeach()
if(missing)
  message(FATAL_ERROR "${SOURCE}: lcm-gen's message types are not all re-exported: add, in "
                      "lcm-gen's order (lcmtypes/CMakeLists.txt), ${missing}")
endif()
file(COPY_FILE ${SOURCE} ${TARGET} ONLY_IF_DIFFERENT)
