# Message types, generated at build time with Debian's lcm-gen.
set(SHOAL_LCM_FILES
  shoal_image_t.lcm shoal_depth_t.lcm shoal_fin_cmd_t.lcm shoal_leader_obs_t.lcm
  shoal_leader_estimate_t.lcm shoal_tick_t.lcm shoal_hello_t.lcm shoal_run_info_t.lcm
  shoal_truth_t.lcm shoal_led_rays_t.lcm shoal_run_summary_t.lcm shoal_vision_blobs_t.lcm
  shoal_shm_images_t.lcm)
set(SHOAL_LCM_TYPES
  image_t depth_t fin_cmd_t leader_obs_t leader_estimate_t tick_t hello_t run_info_t
  robot_truth_t truth_t led_rays_t run_summary_t vision_blob_t vision_blobs_t shm_images_t)

set(cpp_dir ${PROJECT_BINARY_DIR}/lcmtypes/cpp)
set(py_dir ${PROJECT_BINARY_DIR}/python)
list(TRANSFORM SHOAL_LCM_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE lcm_paths)
set(cpp_headers "")
set(py_files "")
foreach(t ${SHOAL_LCM_TYPES})
  list(APPEND cpp_headers ${cpp_dir}/shoal/${t}.hpp)
  list(APPEND py_files ${py_dir}/shoal/${t}.py)
endforeach()

add_custom_command(
  OUTPUT ${cpp_headers}
  COMMAND ${LCM_GEN} -x --cpp-std=c++11 --cpp-hpath ${cpp_dir} ${lcm_paths}
  DEPENDS ${lcm_paths}
  COMMENT "lcm-gen: C++ message types")
add_custom_command(
  OUTPUT ${py_files} ${py_dir}/shoal/__init__.py
  COMMAND ${LCM_GEN} -p --ppath ${py_dir} ${lcm_paths}
  DEPENDS ${lcm_paths}
  COMMENT "lcm-gen: Python message types")
add_custom_target(shoal_lcmtypes_gen ALL DEPENDS ${cpp_headers} ${py_files})

add_library(shoal_lcmtypes INTERFACE)
add_library(shoal::lcmtypes ALIAS shoal_lcmtypes)
add_dependencies(shoal_lcmtypes shoal_lcmtypes_gen)
target_include_directories(shoal_lcmtypes SYSTEM INTERFACE $<BUILD_INTERFACE:${cpp_dir}>)
# Installed, beside shoal's headers (an imported target's headers are system headers anyway).
target_include_directories(shoal_lcmtypes INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(shoal_lcmtypes INTERFACE PkgConfig::LCM)

# A types jar for lcm-spy, where a JDK and Debian's lcm.jar are present.
find_package(Java QUIET COMPONENTS Development)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(Java_FOUND AND LCM_JAR)
  include(UseJava)
  set(java_dir ${PROJECT_BINARY_DIR}/lcmtypes/java)
  set(java_files "")
  foreach(t ${SHOAL_LCM_TYPES})
    list(APPEND java_files ${java_dir}/shoal/${t}.java)
  endforeach()
  add_custom_command(
    OUTPUT ${java_files}
    COMMAND ${LCM_GEN} -j --jpath ${java_dir} ${lcm_paths}
    DEPENDS ${lcm_paths}
    COMMENT "lcm-gen: Java message types")
  add_jar(shoal_lcmtypes_jar SOURCES ${java_files} INCLUDE_JARS ${LCM_JAR}
          OUTPUT_NAME shoal-lcmtypes OUTPUT_DIR ${PROJECT_BINARY_DIR}/share/java)
endif()
