# Finds the OpenCV modules shoal uses and defines ShoalOpenCV::opencv (core, imgproc, imgcodecs:
# the vision and its tests) and, when the component `videoio` is asked for
# (find_package(ShoalOpenCV COMPONENTS videoio)), ShoalOpenCV::videoio (V4L2 devices and video
# files: shoal-camera alone links it, so the vision does not load FFmpeg and GStreamer). Debian
# ships OpenCV's CMake package only in libopencv-dev, which pulls in every module with VTK, Qt
# and GDAL; the per-module -dev packages carry headers and libraries.
set(_shoal_cv_videoio FALSE)
if("videoio" IN_LIST ShoalOpenCV_FIND_COMPONENTS)
  set(_shoal_cv_videoio TRUE)
endif()
set(_shoal_cv_modules core imgproc imgcodecs)
if(_shoal_cv_videoio)
  list(APPEND _shoal_cv_modules videoio)
endif()
find_package(OpenCV QUIET COMPONENTS ${_shoal_cv_modules})
if(OpenCV_FOUND)
  if(NOT TARGET ShoalOpenCV::opencv)
    add_library(ShoalOpenCV::opencv INTERFACE IMPORTED)
    target_link_libraries(ShoalOpenCV::opencv INTERFACE opencv_core opencv_imgproc opencv_imgcodecs)
    target_include_directories(ShoalOpenCV::opencv INTERFACE ${OpenCV_INCLUDE_DIRS})
  endif()
  if(_shoal_cv_videoio AND NOT TARGET ShoalOpenCV::videoio)
    add_library(ShoalOpenCV::videoio INTERFACE IMPORTED)
    target_link_libraries(ShoalOpenCV::videoio INTERFACE opencv_videoio ShoalOpenCV::opencv)
  endif()
  set(ShoalOpenCV_videoio_FOUND ${_shoal_cv_videoio})
  set(ShoalOpenCV_FOUND TRUE)
  return()
endif()
find_path(ShoalOpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
foreach(mod ${_shoal_cv_modules})
  find_library(ShoalOpenCV_${mod}_LIBRARY opencv_${mod})
endforeach()
if(_shoal_cv_videoio AND ShoalOpenCV_videoio_LIBRARY AND
   EXISTS "${ShoalOpenCV_INCLUDE_DIR}/opencv2/videoio.hpp")
  set(ShoalOpenCV_videoio_FOUND TRUE)
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(ShoalOpenCV REQUIRED_VARS ShoalOpenCV_INCLUDE_DIR
  ShoalOpenCV_core_LIBRARY ShoalOpenCV_imgproc_LIBRARY ShoalOpenCV_imgcodecs_LIBRARY
  HANDLE_COMPONENTS
  REASON_FAILURE_MESSAGE "Debian: libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev, and libopencv-videoio-dev for shoal-camera (scripts/install-deps.sh)")
if(ShoalOpenCV_FOUND AND NOT TARGET ShoalOpenCV::opencv)
  add_library(ShoalOpenCV::opencv INTERFACE IMPORTED)
  target_include_directories(ShoalOpenCV::opencv INTERFACE ${ShoalOpenCV_INCLUDE_DIR})
  target_link_libraries(ShoalOpenCV::opencv INTERFACE ${ShoalOpenCV_imgcodecs_LIBRARY}
    ${ShoalOpenCV_imgproc_LIBRARY} ${ShoalOpenCV_core_LIBRARY})
endif()
if(ShoalOpenCV_FOUND AND ShoalOpenCV_videoio_FOUND AND NOT TARGET ShoalOpenCV::videoio)
  add_library(ShoalOpenCV::videoio INTERFACE IMPORTED)
  target_link_libraries(ShoalOpenCV::videoio INTERFACE ${ShoalOpenCV_videoio_LIBRARY}
    ShoalOpenCV::opencv)
endif()
