// Where a launcher finds the robot-side programs it starts, and how it runs them: from this
// build's bin/ natively, or from a robot build of another architecture (`shoal-run --robot-bin
// build-robot-arm64/bin`) through that architecture's qemu-user emulator on the sysroot the
// robot build linked against.
#pragma once

#include <string>
#include <vector>

namespace shoal::launch {

enum class ElfMachine { kUnknown, kX86_64, kAarch64, kArm, kOther };
const char* elf_machine_name(ElfMachine m);
// The machine an executable is built for, from its ELF header; kUnknown when the file is not
// an ELF executable (or cannot be read).
ElfMachine elf_machine(const std::string& path);
// The machine this program runs on (its own ELF header).
ElfMachine host_machine();

struct RobotBinaries {
  std::string dir;                    // holds shoal-vision and shoal-controller
  ElfMachine machine = ElfMachine::kUnknown;
  std::vector<std::string> emulator;  // prefix of every command line; empty when native
  std::string sysroot;                // the emulator's -L root; empty when native
  // Whether they can read the sim's frames from shared memory: 32-bit ARM as Debian's armel
  // builds it (ARMv5TE) has no lock-free 64-bit atomics for the frames' sequence lock.
  bool shares_frames() const { return machine != ElfMachine::kArm; }
  // argv for `program` (shoal-vision, shoal-controller) in dir, emulated where needed.
  std::vector<std::string> command(const std::string& program) const;
};

// Checks DIR's shoal-vision and shoal-controller and works out how to run them: natively when
// they are built for this machine, else through qemu-aarch64-static or qemu-arm-static (found
// on PATH) with -L on `sysroot`, or DIR/../sysroot when `sysroot` is empty. Throws
// std::runtime_error naming what is missing (a program, the emulator, the sysroot) or foreign.
RobotBinaries find_robot_binaries(const std::string& dir, const std::string& sysroot = "");

}  // namespace shoal::launch
