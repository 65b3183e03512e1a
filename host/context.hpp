// Context (DESIGN §2): the loader (dlopen-ed), the instance (validation layer in Debug builds when
// installed), the physical device and one compute queue, plus the limits the kernels are sized by.
//
// Device choice: an explicit index (--device N / IVMESH_DEVICE, counted in the loader's enumeration
// order, CPU devices such as lavapipe included) wins; otherwise the best type, discrete > integrated
// > virtual > CPU, first in enumeration order among equals. With allow_cpu_device = false (what
// `--backend auto` asks for) CPU-emulated devices are never chosen implicitly.
//
// Every Vulkan failure becomes an ivmesh::Error of kind `device` whose message is one line naming
// what was being done and the VkResult. For tests, IVMESH_FORCE_DEVICE_FAILURE forces each failure:
//   noloader  dlopen a library name that does not exist (a real "no loader" failure)
//   nodevice  the instance reports no physical devices
//   oom       the first device-memory allocation fails with VK_ERROR_OUT_OF_DEVICE_MEMORY
//   lost      the first queue submission fails with VK_ERROR_DEVICE_LOST
//   crash     the process dies (SIGKILL) opening the context, as a broken driver may; only auto's
//             probe in a child process (host/probe.hpp) survives it
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "host/vk.hpp"

namespace ivmesh::host {

class Pipeline;

enum class ForcedFailure { none, noloader, nodevice, oom, lost, crash };

// The forced failure named by IVMESH_FORCE_DEVICE_FAILURE (unset or empty: none; an unknown value
// is a usage Error).
ForcedFailure forced_failure_from_env();

struct ContextOptions {
  int device = -1;                  // explicit physical-device index; -1: choose by type
  bool allow_cpu_device = true;     // false: never choose a CPU-emulated device implicitly
  std::string loader = "libvulkan.so.1";
  ForcedFailure forced = ForcedFailure::none;
  uint64_t max_chunk_bytes = 0;     // test hook: a smaller limit than maxStorageBufferRange
};

struct PhysicalDeviceInfo {
  uint32_t index = 0;
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
};

const char* device_type_name(VkPhysicalDeviceType t);

class Context {
 public:
  explicit Context(const ContextOptions& options);  // throws Error{device}
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Throws Error{device} for a failed result: "vulkan: <what> failed on <device>: <VkResult>".
  void check(VkResult r, const std::string& what) const;

  // The largest range one descriptor may bind, after the test hook. Arrays larger than this live in
  // one allocation and are bound as windows of at most chunk_bytes() (Buffer::window).
  uint64_t chunk_bytes() const { return chunk_bytes_; }
  // The largest single allocation: maxMemoryAllocationSize (Vulkan 1.1), capped by the heap.
  uint64_t max_allocation_bytes() const { return max_allocation_bytes_; }
  // minStorageBufferOffsetAlignment: every window's offset is a multiple of it (a power of 2, ≤ 256).
  uint64_t offset_alignment() const { return offset_alignment_; }
  // Memory type index with all of `required` among `type_bits`; prefers `preferred` too.
  uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                       VkMemoryPropertyFlags preferred) const;
  // The pipeline of shaders/<name>.comp, created on first use.
  Pipeline& pipeline(const std::string& name, uint32_t bindings, uint32_t push_bytes);

  // Forced failures (tests): consumed once each.
  bool take_forced_oom() const;
  bool take_forced_lost() const;
  bool lost() const { return lost_; }
  void mark_lost() const { lost_ = true; }

  VkApi vk;
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  uint32_t timestamp_bits = 0;
  VkPhysicalDeviceProperties properties{};
  VkPhysicalDeviceMemoryProperties memory{};
  VkCommandPool command_pool = VK_NULL_HANDLE;
  PhysicalDeviceInfo info;
  std::vector<PhysicalDeviceInfo> all_devices;
  uint32_t workgroup_size = 256;
  bool has_float64 = false;  // shaderFloat64 (enabled when supported)

 private:
  void load_loader(const std::string& name);
  void destroy();

  uint64_t chunk_bytes_ = 0;
  uint64_t max_allocation_bytes_ = 0;
  uint64_t offset_alignment_ = 16;
  mutable ForcedFailure forced_ = ForcedFailure::none;
  mutable bool lost_ = false;
  std::map<std::string, std::unique_ptr<Pipeline>> pipelines_;
};

}  // namespace ivmesh::host
