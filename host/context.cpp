#include "host/context.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>

#include "core/error.hpp"
#include "host/pipeline.hpp"

namespace ivmesh::host {

const char* result_name(VkResult r) {
  switch (r) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_INCOMPLETE: return "VK_INCOMPLETE";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY (out of host memory)";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY (out of device memory)";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST (device lost)";
    case VK_ERROR_MEMORY_MAP_FAILED: return "VK_ERROR_MEMORY_MAP_FAILED";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER (no Vulkan driver)";
    case VK_ERROR_TOO_MANY_OBJECTS: return "VK_ERROR_TOO_MANY_OBJECTS";
    case VK_ERROR_OUT_OF_POOL_MEMORY: return "VK_ERROR_OUT_OF_POOL_MEMORY";
    default: return "VkResult error";
  }
}

const char* device_type_name(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU device";
    default: return "other device";
  }
}

ForcedFailure forced_failure_from_env() {
  const char* e = std::getenv("IVMESH_FORCE_DEVICE_FAILURE");
  if (!e || !*e) return ForcedFailure::none;
  const std::string v = e;
  if (v == "noloader") return ForcedFailure::noloader;
  if (v == "nodevice") return ForcedFailure::nodevice;
  if (v == "oom") return ForcedFailure::oom;
  if (v == "lost") return ForcedFailure::lost;
  if (v == "crash") return ForcedFailure::crash;
  throw usage_error("IVMESH_FORCE_DEVICE_FAILURE=" + v + ": expected noloader, nodevice, oom, lost or crash");
}

namespace {

int type_rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

}  // namespace

void Context::check(VkResult r, const std::string& what) const {
  if (r == VK_SUCCESS) return;
  if (r == VK_ERROR_DEVICE_LOST) lost_ = true;
  std::string where = info.name.empty() ? std::string() : " on " + info.name;
  throw device_error("vulkan: " + what + " failed" + where + ": " + result_name(r));
}

void Context::load_loader(const std::string& name) {
  // The forced "noloader" failure is real: it asks the dynamic linker for a library that is not there.
  const std::string lib = forced_ == ForcedFailure::noloader ? "libivmesh-no-such-vulkan-loader.so.1" : name;
  vk.library = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!vk.library) {
    const char* why = dlerror();
    throw device_error("vulkan: cannot load the Vulkan loader " + lib + " (" +
                       (why ? std::string(why) : std::string("not found")) +
                       "); install libvulkan1 and a Vulkan driver");
  }
  vk.vkGetInstanceProcAddr =
      reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(vk.library, "vkGetInstanceProcAddr"));
  if (!vk.vkGetInstanceProcAddr)
    throw device_error("vulkan: " + lib + " has no vkGetInstanceProcAddr; not a Vulkan loader");
#define IVMESH_VK_LOAD(fn)                                                                    \
  vk.fn = reinterpret_cast<PFN_##fn>(vk.vkGetInstanceProcAddr(VK_NULL_HANDLE, #fn));          \
  if (!vk.fn) throw device_error("vulkan: the loader " + lib + " lacks " #fn);
  IVMESH_VK_GLOBAL_FNS(IVMESH_VK_LOAD)
#undef IVMESH_VK_LOAD
}

Context::Context(const ContextOptions& options) : forced_(options.forced) {
  if (forced_ == ForcedFailure::crash) raise(SIGKILL);
  try {
    load_loader(options.loader);

    VkApplicationInfo app{};
    app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
    app.pApplicationName = "ivmesh";
    app.applicationVersion = 1;
    app.pEngineName = "ivmesh";
    app.apiVersion = VK_API_VERSION_1_1;
    std::vector<const char*> layers;
#ifndef NDEBUG
    {
      uint32_t n = 0;
      vk.vkEnumerateInstanceLayerProperties(&n, nullptr);
      std::vector<VkLayerProperties> props(n);
      vk.vkEnumerateInstanceLayerProperties(&n, props.data());
      for (const auto& p : props)
        if (std::strcmp(p.layerName, "VK_LAYER_KHRONOS_validation") == 0)
          layers.push_back("VK_LAYER_KHRONOS_validation");
    }
#endif
    VkInstanceCreateInfo ici{};
    ici.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
    ici.pApplicationInfo = &app;
    ici.enabledLayerCount = uint32_t(layers.size());
    ici.ppEnabledLayerNames = layers.data();
    check(vk.vkCreateInstance(&ici, nullptr, &instance), "creating the Vulkan instance");
#define IVMESH_VK_LOAD(fn)                                                                  \
  vk.fn = reinterpret_cast<PFN_##fn>(vk.vkGetInstanceProcAddr(instance, #fn));              \
  if (!vk.fn) throw device_error("vulkan: the instance lacks " #fn);
    IVMESH_VK_INSTANCE_FNS(IVMESH_VK_LOAD)
#undef IVMESH_VK_LOAD

    uint32_t count = 0;
    VkResult r = vk.vkEnumeratePhysicalDevices(instance, &count, nullptr);
    if (r != VK_SUCCESS && r != VK_INCOMPLETE) check(r, "listing Vulkan devices");
    std::vector<VkPhysicalDevice> devices(count);
    if (count) vk.vkEnumeratePhysicalDevices(instance, &count, devices.data());
    devices.resize(count);
    if (forced_ == ForcedFailure::nodevice) devices.clear();
    if (devices.empty()) throw device_error("vulkan: no Vulkan device found (the loader lists none)");
    for (uint32_t i = 0; i < devices.size(); ++i) {
      VkPhysicalDeviceProperties p;
      vk.vkGetPhysicalDeviceProperties(devices[i], &p);
      all_devices.push_back({i, p.deviceName, p.deviceType});
    }
    int chosen = -1;
    if (options.device >= 0) {
      if (size_t(options.device) >= devices.size()) {
        std::string list;
        for (const auto& d : all_devices)
          list += (list.empty() ? "" : ", ") + std::to_string(d.index) + ": " + d.name;
        throw device_error("vulkan: device " + std::to_string(options.device) + " does not exist (" +
                           std::to_string(devices.size()) + " device(s): " + list + ")");
      }
      chosen = options.device;
    } else {
      for (const auto& d : all_devices) {
        if (!options.allow_cpu_device && d.type == VK_PHYSICAL_DEVICE_TYPE_CPU) continue;
        if (chosen < 0 || type_rank(d.type) < type_rank(all_devices[size_t(chosen)].type))
          chosen = int(d.index);
      }
      if (chosen < 0)
        throw device_error("vulkan: no hardware GPU (only " + all_devices[0].name +
                           ", a CPU-emulated device; choose it with --device 0)");
    }
    physical = devices[size_t(chosen)];
    info = all_devices[size_t(chosen)];
    vk.vkGetPhysicalDeviceProperties(physical, &properties);
    vk.vkGetPhysicalDeviceMemoryProperties(physical, &memory);

    uint32_t nq = 0;
    vk.vkGetPhysicalDeviceQueueFamilyProperties(physical, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> qf(nq);
    vk.vkGetPhysicalDeviceQueueFamilyProperties(physical, &nq, qf.data());
    int family = -1;
    for (uint32_t i = 0; i < nq; ++i) {  // prefer a compute queue without graphics (async compute)
      if (!(qf[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
      if (family < 0 || !(qf[i].queueFlags & VK_QUEUE_GRAPHICS_BIT)) family = int(i);
    }
    if (family < 0) throw device_error("vulkan: " + info.name + " has no compute queue");
    queue_family = uint32_t(family);
    timestamp_bits = properties.limits.timestampComputeAndGraphics || !(qf[queue_family].queueFlags & VK_QUEUE_GRAPHICS_BIT)
                         ? qf[queue_family].timestampValidBits
                         : 0;

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{};
    qci.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    qci.queueFamilyIndex = queue_family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    // float64: the octree kernels (hermite, QEF, error) compute in double where the device has it.
    VkPhysicalDeviceFeatures supported{}, enabled{};
    vk.vkGetPhysicalDeviceFeatures(physical, &supported);
    has_float64 = supported.shaderFloat64 == VK_TRUE;
    enabled.shaderFloat64 = supported.shaderFloat64;
    VkDeviceCreateInfo dci{};
    dci.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.pEnabledFeatures = &enabled;
    check(vk.vkCreateDevice(physical, &dci, nullptr, &device), "creating the logical device");
#define IVMESH_VK_LOAD(fn)                                                               \
  vk.fn = reinterpret_cast<PFN_##fn>(vk.vkGetDeviceProcAddr(device, #fn));              \
  if (!vk.fn) throw device_error("vulkan: the device lacks " #fn);
    IVMESH_VK_DEVICE_FNS(IVMESH_VK_LOAD)
#undef IVMESH_VK_LOAD
    vk.vkGetDeviceQueue(device, queue_family, 0, &queue);

    VkCommandPoolCreateInfo pci{};
    pci.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queue_family;
    check(vk.vkCreateCommandPool(device, &pci, nullptr, &command_pool), "creating a command pool");

    // Chunk limit: the descriptor range, capped so one slab's buffers stay a small part of memory.
    uint64_t heap = 0;
    for (uint32_t i = 0; i < memory.memoryHeapCount; ++i)
      if (memory.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
        heap = std::max<uint64_t>(heap, memory.memoryHeaps[i].size);
    chunk_bytes_ = std::min<uint64_t>(properties.limits.maxStorageBufferRange, uint64_t(256) << 20);
    if (heap) chunk_bytes_ = std::min<uint64_t>(chunk_bytes_, heap / 8);
    if (options.max_chunk_bytes) chunk_bytes_ = std::min<uint64_t>(chunk_bytes_, options.max_chunk_bytes);
    offset_alignment_ = std::max<uint64_t>(4, properties.limits.minStorageBufferOffsetAlignment);
    // Whole arrays are single allocations (bound in windows), so their limit is the allocation size:
    // maxMemoryAllocationSize where the device reports it, never more than the heap (1 GiB, the
    // spec's guaranteed minimum, when neither is known).
    max_allocation_bytes_ = heap ? heap : uint64_t(1) << 30;
    vk.vkGetPhysicalDeviceProperties2 = reinterpret_cast<PFN_vkGetPhysicalDeviceProperties2>(
        vk.vkGetInstanceProcAddr(instance, "vkGetPhysicalDeviceProperties2"));
    if (vk.vkGetPhysicalDeviceProperties2 && properties.apiVersion >= VK_API_VERSION_1_1) {
      VkPhysicalDeviceMaintenance3Properties m3{};
      m3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES;
      VkPhysicalDeviceProperties2 p2{};
      p2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
      p2.pNext = &m3;
      vk.vkGetPhysicalDeviceProperties2(physical, &p2);
      if (m3.maxMemoryAllocationSize) max_allocation_bytes_ = std::min<uint64_t>(max_allocation_bytes_, m3.maxMemoryAllocationSize);
    }
    workgroup_size = std::min<uint32_t>(256, properties.limits.maxComputeWorkGroupSize[0]);
    workgroup_size = std::min<uint32_t>(workgroup_size, properties.limits.maxComputeWorkGroupInvocations);
  } catch (...) {
    destroy();
    throw;
  }
}

Context::~Context() { destroy(); }

void Context::destroy() {
  pipelines_.clear();
  if (device) {
    if (!lost_) vk.vkDeviceWaitIdle(device);
    if (command_pool) vk.vkDestroyCommandPool(device, command_pool, nullptr);
    vk.vkDestroyDevice(device, nullptr);
    device = VK_NULL_HANDLE;
  }
  if (instance) {
    vk.vkDestroyInstance(instance, nullptr);
    instance = VK_NULL_HANDLE;
  }
  if (vk.library) {
    dlclose(vk.library);
    vk.library = nullptr;
  }
}

uint32_t Context::memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                              VkMemoryPropertyFlags preferred) const {
  int fallback = -1;
  for (uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    const auto f = memory.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return i;
    if (fallback < 0) fallback = int(i);
  }
  if (fallback < 0) throw device_error("vulkan: " + info.name + " has no suitable memory type");
  return uint32_t(fallback);
}

Pipeline& Context::pipeline(const std::string& name, uint32_t bindings, uint32_t push_bytes) {
  auto it = pipelines_.find(name);
  if (it == pipelines_.end())
    it = pipelines_.emplace(name, std::make_unique<Pipeline>(*this, name, bindings, push_bytes, workgroup_size))
             .first;
  return *it->second;
}

bool Context::take_forced_oom() const {
  if (forced_ != ForcedFailure::oom) return false;
  forced_ = ForcedFailure::none;
  return true;
}

bool Context::take_forced_lost() const {
  if (forced_ != ForcedFailure::lost) return false;
  forced_ = ForcedFailure::none;
  return true;
}

}  // namespace ivmesh::host
