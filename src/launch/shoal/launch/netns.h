// A private network namespace with loopback up and multicast routed on it (224.0.0.0/4 dev lo):
// LCM's udpm traffic then never leaves the machine, and runs side by side cannot hear each
// other. The one way shoal makes one: shoal-run, shoal-netns (the tests' and the sweep runner's
// wrapper) and anything else that launches a run call isolate_network().
#pragma once

#include <string>

namespace shoal::launch {

// Set in the environment of what runs inside (SHOAL_IN_NETNS=1), so that a wrapper inside
// another does not isolate twice.
inline constexpr const char* kInNetnsVar = "SHOAL_IN_NETNS";

// Moves this process (and so every child it starts from now on) into a private network
// namespace: a plain one as root, else a user namespace that maps us to root and a network
// namespace in it. Returns what was made ("a private network namespace", "a private user and
// network namespace"), or "" when the rights or the `ip` tool are missing (nothing changed but,
// at worst, an empty namespace of our own).
std::string isolate_network();

}  // namespace shoal::launch
