# shoal_camera: sources, conversion, switch and capture cycle without devices; the process's
# errors on a private bus (errors.sh); with the simulator, its images through shoal-camera and
# shoal-vision give the vision's estimates bit for bit (vision_bits.sh).
shoal_test(camera_source_test source_test.cc LIBS shoal::camera)
shoal_test(camera_convert_test convert_test.cc LIBS shoal::camera)
shoal_test(camera_frame_source_test frame_source_test.cc LIBS shoal::camera ShoalOpenCV::videoio)
shoal_test(camera_switch_test switch_command_test.cc LIBS shoal::camera)
shoal_test(camera_capture_test capture_test.cc LIBS shoal::camera shoal::vision)
shoal_test(camera_schedule_test schedule_test.cc LIBS shoal::camera)
shoal_test(camera_config_test config_test.cc LIBS shoal::camera)
# The recorded bus, read back: estimates, and the sim path's against the camera's.
add_executable(camera_vision_check vision_check.cc)
target_link_libraries(camera_vision_check PRIVATE shoal::analysis shoal::vision ShoalOpenCV::opencv)
set_target_properties(camera_vision_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test-bin)
shoal_netns_test(camera_errors TIMEOUT 300
                 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/errors.sh $<TARGET_FILE:camera_vision_check>)
if(SHOAL_BUILD_SIM)
  shoal_netns_test(camera_vision_bits TIMEOUT 300
                   COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vision_bits.sh $<TARGET_FILE:camera_vision_check>)
endif()
