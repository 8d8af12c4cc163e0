# Cross builds of the robot side with Debian's own cross compilers (crossbuild-essential-ARCH)
# against a sysroot of the target's Debian 12 -dev packages (scripts/robot-sysroot.sh): the
# target's LCM, yaml-cpp and OpenCV cannot be installed beside the host's (not Multi-Arch: same),
# so they live in the sysroot. Included by the per-architecture files beside this one, which set
# SHOAL_CROSS_TRIPLE, SHOAL_CROSS_PROCESSOR and SHOAL_CROSS_QEMU.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR ${SHOAL_CROSS_PROCESSOR})

# The sysroot: -DSHOAL_SYSROOT=PATH, else build-dir/sysroot (where `make robot ARCH=...` makes
# it). try_compile projects see the same value.
if(NOT SHOAL_SYSROOT)
  if(DEFINED ENV{SHOAL_SYSROOT})
    set(SHOAL_SYSROOT "$ENV{SHOAL_SYSROOT}")
  else()
    set(SHOAL_SYSROOT "${CMAKE_BINARY_DIR}/sysroot")
  endif()
endif()
set(SHOAL_SYSROOT "${SHOAL_SYSROOT}" CACHE PATH "Target root holding the robot side's -dev packages")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES SHOAL_SYSROOT SHOAL_CROSS_TRIPLE)
if(NOT EXISTS "${SHOAL_SYSROOT}/usr/include")
  message(FATAL_ERROR "cross build: no sysroot at ${SHOAL_SYSROOT} "
                      "(make it with: scripts/robot-sysroot.sh ${SHOAL_CROSS_TRIPLE} ${SHOAL_SYSROOT})")
endif()

set(CMAKE_SYSROOT "${SHOAL_SYSROOT}")
set(CMAKE_C_COMPILER ${SHOAL_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${SHOAL_CROSS_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${SHOAL_CROSS_TRIPLE})

# Libraries, headers and CMake packages from the sysroot only; programs (lcm-gen, python3)
# from the host.
set(CMAKE_FIND_ROOT_PATH "${SHOAL_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (LCM, glib) reads the target's .pc files and prefixes their paths with the sysroot.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${SHOAL_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${SHOAL_SYSROOT}/usr/lib/${SHOAL_CROSS_TRIPLE}/pkgconfig:${SHOAL_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# What was built runs under qemu-user on the sysroot's loader and libraries: ctest, and
# every test that starts a built program (SHOAL_EMULATOR in the tests' environment).
find_program(SHOAL_QEMU ${SHOAL_CROSS_QEMU} REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR "${SHOAL_QEMU};-L;${SHOAL_SYSROOT}")
