# Finds the three OpenCV modules shoal uses (core, imgproc, imgcodecs) and defines
# ShoalOpenCV::opencv. Debian ships OpenCV's CMake package only in libopencv-dev, which pulls in
# every module with VTK, Qt and GDAL; the per-module -dev packages carry headers and libraries.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(OpenCV_FOUND)
  add_library(ShoalOpenCV::opencv INTERFACE IMPORTED)
  target_link_libraries(ShoalOpenCV::opencv INTERFACE ${OpenCV_LIBS})
  target_include_directories(ShoalOpenCV::opencv INTERFACE ${OpenCV_INCLUDE_DIRS})
  set(ShoalOpenCV_FOUND TRUE)
  return()
endif()
find_path(ShoalOpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
foreach(mod core imgproc imgcodecs)
  find_library(ShoalOpenCV_${mod}_LIBRARY opencv_${mod})
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(ShoalOpenCV REQUIRED_VARS ShoalOpenCV_INCLUDE_DIR
  ShoalOpenCV_core_LIBRARY ShoalOpenCV_imgproc_LIBRARY ShoalOpenCV_imgcodecs_LIBRARY)
if(ShoalOpenCV_FOUND AND NOT TARGET ShoalOpenCV::opencv)
  add_library(ShoalOpenCV::opencv INTERFACE IMPORTED)
  target_include_directories(ShoalOpenCV::opencv INTERFACE ${ShoalOpenCV_INCLUDE_DIR})
  target_link_libraries(ShoalOpenCV::opencv INTERFACE ${ShoalOpenCV_imgcodecs_LIBRARY}
    ${ShoalOpenCV_imgproc_LIBRARY} ${ShoalOpenCV_core_LIBRARY})
endif()
