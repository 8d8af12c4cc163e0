// Arithmetic whose bits do not depend on the machine, for what the robot side computes: its
// vision and controller give the same bits on x86-64 and aarch64 (README, "Determinism across
// architectures").
#pragma once

#include <cmath>

namespace shoal {

// The length of (x, y), sqrt(x^2 + y^2): one multiply, add and square root, each correctly
// rounded by IEEE 754 on every machine. std::hypot guards against overflow, which metres and
// pixels never come near, and glibc computes it by other means on x86-64 and aarch64, whose
// results differ in the last bit for some inputs.
inline double hypot(double x, double y) { return std::sqrt(x * x + y * y); }

}  // namespace shoal
