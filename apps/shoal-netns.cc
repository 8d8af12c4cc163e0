// shoal-netns CMD [ARGS...]: runs CMD in a private network namespace with loopback up and
// multicast routed on it (shoal/launch/netns.h), so that LCM's udpm traffic never leaves the
// machine and parallel runs cannot hear each other. Inside one already (SHOAL_IN_NETNS=1), it
// runs CMD as it is. The tests (CMake's multi-process tests) and the sweep runner use it.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "shoal/launch/netns.h"

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: shoal-netns CMD [ARGS...]\n");
    return 2;
  }
  const char* inside = std::getenv(shoal::launch::kInNetnsVar);
  if (!(inside && std::string(inside) == "1") && shoal::launch::isolate_network().empty()) {
    std::fprintf(stderr,
                 "shoal-netns: error: cannot make a private network namespace (needs root, or "
                 "unprivileged user namespaces, and the `ip` tool of iproute2)\n");
    return 1;
  }
  execvp(argv[1], argv + 1);
  std::fprintf(stderr, "shoal-netns: error: cannot run %s: %s\n", argv[1], std::strerror(errno));
  return 127;
}
