cmake_minimum_required(VERSION 3.25)
project(shoal VERSION 0.1.0 LANGUAGES C CXX)

option(SHOAL_BUILD_SIM "Build the simulator (needs Bullet and OSMesa)" ON)
option(SHOAL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SHOAL_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)
option(SHOAL_SANITIZE "Build with ASan and UBSan (no recovery)" OFF)
option(SHOAL_WERROR "Treat warnings as errors" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

add_compile_options(-Wall -Wextra -Wpedantic)
# No fused multiply-adds the source does not write: with contraction off, x86-64 and aarch64
# give the robot side's arithmetic the same bits (README, "Determinism across architectures").
# x86-64's baseline has no FMA, so this changes nothing there.
add_compile_options(-ffp-contract=off)
# lcm-gen's decode() reads its hash through a pointer GCC cannot follow once inlined: a false
# positive inside generated code, which SYSTEM includes do not silence after inlining.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-maybe-uninitialized)
endif()
if(SHOAL_WERROR)
  add_compile_options(-Werror)
endif()
if(SHOAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

# Dependencies. Bullet and OSMesa only for the simulator; the robot-side processes never see them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
# videoio: shoal-camera's V4L2 devices and video files (the vision needs core, imgproc, imgcodecs).
find_package(ShoalOpenCV REQUIRED COMPONENTS videoio)
if(SHOAL_BUILD_SIM)
  # The float64 build of Debian's Bullet: double precision keeps slow, small robots exact.
  pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  find_package(PNG REQUIRED)
endif()

include(GNUInstallDirs)
include(ShoalHelpers)
include(ShoalProtocol)
string(TIMESTAMP SHOAL_BUILD_DATE "%Y-%m-%d" UTC)

add_subdirectory(lcmtypes)
add_subdirectory(src/python)
add_subdirectory(src/common)
add_subdirectory(src/vision)
add_subdirectory(src/camera)
add_subdirectory(src/controller)
add_subdirectory(src/analysis)
add_subdirectory(src/launch)
if(SHOAL_BUILD_SIM)
  add_subdirectory(src/sim)
  add_subdirectory(src/python/ext)  # shoal.sim: the engine as a Python extension
endif()
add_subdirectory(apps)
include(ShoalInstall)

if(SHOAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(test)
endif()
if(SHOAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
