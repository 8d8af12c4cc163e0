#include "shoal/launch/robot_binaries.h"

#include <elf.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace shoal::launch {
namespace {

bool is_dir(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// `name` on PATH, or "" when it is not there.
std::string on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string candidate = dirs.substr(start, end - start) + "/" + name;
    if (end > start && access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return "";
}

const char* emulator_for(ElfMachine m) {
  switch (m) {
    case ElfMachine::kAarch64: return "qemu-aarch64-static";
    case ElfMachine::kArm: return "qemu-arm-static";
    default: return nullptr;
  }
}

}  // namespace

const char* elf_machine_name(ElfMachine m) {
  switch (m) {
    case ElfMachine::kX86_64: return "x86-64";
    case ElfMachine::kAarch64: return "aarch64";
    case ElfMachine::kArm: return "arm";
    case ElfMachine::kOther: return "another machine";
    case ElfMachine::kUnknown: break;
  }
  return "not an ELF executable";
}

ElfMachine elf_machine(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char ident[EI_NIDENT + 4] = {};  // e_ident, e_type (2 bytes), e_machine (2 bytes)
  if (!in.read(reinterpret_cast<char*>(ident), sizeof ident)) return ElfMachine::kUnknown;
  if (std::memcmp(ident, ELFMAG, SELFMAG) != 0) return ElfMachine::kUnknown;
  // Every machine here is little-endian (ELFDATA2LSB); another byte order is another machine.
  if (ident[EI_DATA] != ELFDATA2LSB) return ElfMachine::kOther;
  const unsigned machine = ident[EI_NIDENT + 2] | (ident[EI_NIDENT + 3] << 8);
  switch (machine) {
    case EM_X86_64: return ElfMachine::kX86_64;
    case EM_AARCH64: return ElfMachine::kAarch64;
    case EM_ARM: return ElfMachine::kArm;
    default: return ElfMachine::kOther;
  }
}

ElfMachine host_machine() {
  static const ElfMachine m = elf_machine("/proc/self/exe");
  return m;
}

std::vector<std::string> RobotBinaries::command(const std::string& program) const {
  std::vector<std::string> argv = emulator;
  argv.push_back(dir + "/" + program);
  return argv;
}

RobotBinaries find_robot_binaries(const std::string& dir, const std::string& sysroot) {
  RobotBinaries b;
  b.dir = dir;
  if (!is_dir(dir)) throw std::runtime_error("robot binaries: no directory " + dir);
  for (const char* program : {"shoal-vision", "shoal-controller"}) {
    const std::string path = dir + "/" + program;
    if (access(path.c_str(), X_OK) != 0) {
      throw std::runtime_error("robot binaries: " + path + " is missing or not executable");
    }
    const ElfMachine m = elf_machine(path);
    if (m == ElfMachine::kUnknown) {
      throw std::runtime_error("robot binaries: " + path + " is " + elf_machine_name(m));
    }
    if (b.machine != ElfMachine::kUnknown && m != b.machine) {
      throw std::runtime_error("robot binaries: " + dir + " mixes " + elf_machine_name(b.machine) +
                               " and " + elf_machine_name(m) + " programs");
    }
    b.machine = m;
  }
  if (b.machine == host_machine()) return b;
  const char* qemu = emulator_for(b.machine);
  if (!qemu) {
    throw std::runtime_error(std::string("robot binaries: ") + dir + " holds programs for " +
                             elf_machine_name(b.machine) + ", which no emulator here runs");
  }
  const std::string emulator = on_path(qemu);
  if (emulator.empty()) {
    throw std::runtime_error(std::string("robot binaries: ") + dir + " holds " +
                             elf_machine_name(b.machine) + " programs, and " + qemu +
                             " is not on PATH (Debian's qemu-user-static)");
  }
  b.sysroot = sysroot.empty() ? dir + "/../sysroot" : sysroot;
  if (!is_dir(b.sysroot + "/usr/lib")) {
    throw std::runtime_error("robot binaries: no sysroot at " + b.sysroot + " for the " +
                             elf_machine_name(b.machine) + " programs in " + dir +
                             " (give --robot-sysroot PATH)");
  }
  b.emulator = {emulator, "-L", b.sysroot};
  return b;
}

}  // namespace shoal::launch
