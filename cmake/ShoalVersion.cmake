# Writes the version header from `git describe` at build time (not only when CMake configures),
# so that a binary's SHOAL_RUN_INFO names the commit it was built from. Rewrites the header only
# when the text changes, so an unchanged version rebuilds nothing.
#   cmake -DSOURCE_DIR=... -DIN=version.h.in -DOUT=version.h -DPROJECT_VERSION=x.y.z -P ShoalVersion.cmake
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE SHOAL_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SHOAL_GIT_VERSION)
  set(SHOAL_GIT_VERSION unknown)
endif()
set(SHOAL_VERSION_STRING "${PROJECT_VERSION}+${SHOAL_GIT_VERSION}")
configure_file(${IN} ${OUT}.new @ONLY)
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.new ${OUT})
file(REMOVE ${OUT}.new)
