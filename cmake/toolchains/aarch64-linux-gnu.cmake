# arm64: Raspberry Pi Zero 2 W, 3, 4 and 5 on 64-bit Raspberry Pi OS bookworm or Debian 12.
# Used by `make robot ARCH=arm64` (preset robot-arm64).
set(SHOAL_CROSS_TRIPLE aarch64-linux-gnu)
set(SHOAL_CROSS_PROCESSOR aarch64)
set(SHOAL_CROSS_QEMU qemu-aarch64-static)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
