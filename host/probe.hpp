// probe_in_child: opens the Vulkan context `options` asks for in a forked child process and says
// whether that worked, so that `--backend auto` on a machine without a hardware GPU never loads a
// driver into this process. Loading one is not free: Mesa's drivers link LLVM, which stays mapped
// and initialised after vkDestroyInstance and dlclose (+50 MB resident and about 0.25 s per run
// here, with lavapipe, radv and anv installed and no GPU).
//
// Forking is only safe while the process has a single thread (the child calls the Vulkan loader,
// which is not async-signal-safe), so with more threads, or when fork fails, there is no outcome
// and the caller opens the context in-process as before. A child that crashes or hangs (a broken
// driver) is a device failure like any other.
#pragma once
#include <optional>
#include <string>

#include "core/error.hpp"
#include "host/context.hpp"

namespace ivmesh::host {

struct ProbeOutcome {
  bool ok = false;
  ErrorKind kind = ErrorKind::device;  // when !ok: what Context(options) threw
  std::string message;
};

std::optional<ProbeOutcome> probe_in_child(const ContextOptions& options, int timeout_ms = 20000);

}  // namespace ivmesh::host
