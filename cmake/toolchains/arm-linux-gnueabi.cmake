# armel: the original Bluebot's Raspberry Pi Zero W (ARMv6) on Debian 12 armel, whose baseline
# (ARMv5TE, soft-float ABI) the ARMv6 runs. Used by `make robot ARCH=armel` (preset robot-armel).
set(SHOAL_CROSS_TRIPLE arm-linux-gnueabi)
set(SHOAL_CROSS_PROCESSOR arm)
set(SHOAL_CROSS_QEMU qemu-arm-static)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
# GCC notes, at every std::map iterator, that GCC 7.1 changed how ARM passes such arguments:
# nothing to do for code built by one compiler.
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi")
