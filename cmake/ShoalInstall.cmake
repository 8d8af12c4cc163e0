# `cmake --install BUILD --prefix P`: the robot-side libraries as a CMake package, their headers
# and the programs. A project of one's own then takes them with
#   find_package(shoal REQUIRED)
#   target_link_libraries(my_controller PRIVATE shoal::controller)
# (shoal::common holds shoal::Bus and the message types; shoal::vision the vision core). The
# simulator and the analysis stay in the build tree: they need Bullet and OSMesa, or the sim.
include(CMakePackageConfigHelpers)
set(SHOAL_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)

# Exported as shoal::lcmtypes, shoal::common, shoal::controller, shoal::vision: the names the
# build tree's aliases give them.
set_target_properties(shoal_lcmtypes PROPERTIES EXPORT_NAME lcmtypes)
set_target_properties(shoal_common PROPERTIES EXPORT_NAME common)
set_target_properties(shoal_controller PROPERTIES EXPORT_NAME controller)
set_target_properties(shoal_vision PROPERTIES EXPORT_NAME vision)
# A sanitized build's static libraries need the sanitizer runtimes at the final link.
if(SHOAL_SANITIZE)
  target_link_options(shoal_common INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
endif()
install(TARGETS shoal_lcmtypes shoal_common shoal_controller shoal_vision
        EXPORT shoalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# Headers, all under include/shoal/ as in the build: the modules' public headers, the generated
# version header and the generated LCM message types (shoal/*.hpp).
foreach(module common controller vision)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/${module}/shoal/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/shoal/version.h ${PROJECT_BINARY_DIR}/generated/shoal/protocol.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal)
install(DIRECTORY ${PROJECT_BINARY_DIR}/lcmtypes/cpp/shoal/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal FILES_MATCHING PATTERN "*.hpp")

# The package: targets, a config that finds the dependencies again, a version file.
install(EXPORT shoalTargets NAMESPACE shoal:: DESTINATION ${SHOAL_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/shoalConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/shoalConfig.cmake
                              INSTALL_DESTINATION ${SHOAL_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/shoalConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/shoalConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/shoalConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindShoalOpenCV.cmake
        DESTINATION ${SHOAL_INSTALL_CMAKEDIR})

# The programs, and the plotting script shoal-log looks for in ../share/shoal beside bin/.
set(shoal_programs shoal-controller shoal-vision shoal-camera shoal-run shoal-log shoal-netns)
if(SHOAL_BUILD_SIM)
  list(APPEND shoal_programs shoal-sim)
endif()
install(TARGETS ${shoal_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/shoal_plot.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/shoal)
