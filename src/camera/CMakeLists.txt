# shoal_camera: the robot's two cameras -> the image_t messages the vision takes (shoal-camera).
# Runs on the robot: shoal_common, the vision's robot-model rule and OpenCV (videoio for V4L2
# devices and video files, imgcodecs for image sequences); no Bullet, no OSMesa.
add_library(shoal_camera source.cc convert.cc frame_source.cc sequence_source.cc video_source.cc
            switch_command.cc capture.cc schedule.cc config.cc)
add_library(shoal::camera ALIAS shoal_camera)
target_include_directories(shoal_camera PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(shoal_camera PUBLIC shoal::common ShoalOpenCV::opencv
                      PRIVATE shoal::vision ShoalOpenCV::videoio)
