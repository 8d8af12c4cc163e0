# arm64: Raspberry Pi Zero 2 W, 3, 4 and 5 on 64-bit Raspberry Pi OS bookworm or Debian 12.
# Used by `make robot ARCH=arm64` (preset robot-arm64).
set(SHOAL_CROSS_TRIPLE aarch64-linux-gnu)
set(SHOAL_CROSS_PROCESSOR aarch64)
set(SHOAL_CROSS_QEMU qemu-aarch64-static)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
# Eigen's NEON packets multiply-add with one fused instruction where the target has FMA (every
# aarch64 does); x86-64's SSE2 packets multiply, then add. Without the macro Eigen does the same
# here, so the two give the same bits (README, "Determinism across architectures").
set(CMAKE_CXX_FLAGS_INIT "-U__ARM_FEATURE_FMA")
