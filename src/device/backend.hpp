// Backend selection, as every GPU-able stage shares it (DESIGN §1–3): the octree kernels
// (octree/backend.hpp, octree/octree.hpp) and leaf selection's merge (octree/select_device.hpp)
// take a BackendChoice and run through detail::run_backend (device/device_internal.hpp). No Vulkan type appears here: the Vulkan host
// layer (host/) sits behind an opaque session.
//
//   cpu     the stage's reference twins (src/*/ref/), split over slabs for all cores
//   vulkan  the compute shaders on a Vulkan device (lavapipe included); any device failure is an
//           Error{device} with one line naming what failed
//   auto    a hardware GPU (discrete, then integrated, then virtual) when there is one, never a
//           CPU-emulated device such as lavapipe, which is slower than the CPU path; without one,
//           or when the device fails (no loader, no device, out of memory, device lost), the CPU
//           path, with the one-line reason in BackendChoice::note
// An explicit device (--device N, or IVMESH_DEVICE when N is not given) is used with vulkan and
// auto alike, lavapipe included. Both backends give identical arrays.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace ivmesh {

enum class Backend { cpu, vulkan, automatic };

// "cpu" | "vulkan" | "auto"; anything else is a usage Error naming --backend.
Backend parse_backend(const std::string& name);
const char* backend_name(Backend b);

struct DeviceSession;  // the Vulkan context, reused between calls (defined in device/backend.cpp)

struct BackendChoice {
  Backend requested = Backend::automatic;
  int device = -1;  // explicit device index; -1: IVMESH_DEVICE if set, else by type

  // Test hooks.
  bool poison_outputs = false;   // fill every device output with 0xDEADBEEF before dispatching
  uint64_t max_chunk_bytes = 0;  // split device arrays at this size (0: the device's limit)

  // Filled in by each run_* call.
  Backend used = Backend::cpu;
  std::string device_name;                  // the Vulkan device, or "cpu"
  std::string note;                         // why auto fell back to the CPU path (one line), or ""
  std::map<std::string, double> device_ms;  // device time per kernel (timestamp queries), summed
  size_t chunks = 0;                        // slabs the last device run was split into
  std::shared_ptr<DeviceSession> session;
};

// Names of the Vulkan devices the loader lists ("0: llvmpipe (CPU device)"); empty without a
// loader or device. Never throws.
std::vector<std::string> list_devices();

}  // namespace ivmesh
