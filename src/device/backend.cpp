#include "device/backend.hpp"
#include "device/device_internal.hpp"

#include <cstdlib>
#include <mutex>

#include "core/error.hpp"
#include "host/buffer.hpp"
#include "host/context.hpp"
#include "host/probe.hpp"
#include "host/recorder.hpp"

namespace ivmesh {

Backend parse_backend(const std::string& name) {
  if (name == "cpu") return Backend::cpu;
  if (name == "vulkan") return Backend::vulkan;
  if (name == "auto") return Backend::automatic;
  throw usage_error("--backend " + name + ": expected vulkan, cpu or auto");
}

const char* backend_name(Backend b) {
  switch (b) {
    case Backend::cpu: return "cpu";
    case Backend::vulkan: return "vulkan";
    default: return "auto";
  }
}

struct DeviceSession {
  host::ContextOptions options;
  std::unique_ptr<host::Context> ctx;
  std::mutex run;  // one run at a time on the queue
};

namespace {

std::mutex g_cache_mutex;
std::shared_ptr<DeviceSession> g_cache;  // the last session, reused while its options match
// The last failed context creation (no loader, no device, no hardware GPU), so that `auto` on a
// machine without a GPU does not retry the loader on every call.
std::unique_ptr<host::ContextOptions> g_failed_options;
std::string g_failed_message;

int device_from_env() {
  const char* e = std::getenv("IVMESH_DEVICE");
  if (!e || !*e) return -1;
  char* end = nullptr;
  const long v = std::strtol(e, &end, 10);
  if (*end || v < 0 || v > 1000) throw usage_error(std::string("IVMESH_DEVICE=") + e + ": expected a device index");
  return int(v);
}

bool same(const host::ContextOptions& a, const host::ContextOptions& b) {
  return a.device == b.device && a.allow_cpu_device == b.allow_cpu_device && a.loader == b.loader &&
         a.forced == b.forced && a.max_chunk_bytes == b.max_chunk_bytes;
}

std::shared_ptr<DeviceSession> acquire(BackendChoice& choice) {
  host::ContextOptions o;
  o.device = choice.device >= 0 ? choice.device : device_from_env();
  o.allow_cpu_device = choice.requested == Backend::vulkan || o.device >= 0;
  o.forced = host::forced_failure_from_env();
  o.max_chunk_bytes = choice.max_chunk_bytes;
  if (const char* l = std::getenv("IVMESH_VULKAN_LOADER"); l && *l) o.loader = l;
  if (choice.session && same(choice.session->options, o) && !choice.session->ctx->lost()) return choice.session;
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  if (g_cache && same(g_cache->options, o) && !g_cache->ctx->lost()) return choice.session = g_cache;
  g_cache.reset();  // at most one live context
  if (g_failed_options && same(*g_failed_options, o)) throw device_error(g_failed_message);
  auto s = std::make_shared<DeviceSession>();
  s->options = o;
  try {
    // auto: ask a child process first, so that no driver is loaded here unless it has a device
    // auto would use (host/probe.hpp).
    if (!o.allow_cpu_device)
      if (const auto probe = host::probe_in_child(o); probe && !probe->ok) throw Error(probe->kind, probe->message);
    s->ctx = std::make_unique<host::Context>(o);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::device) {
      g_failed_options = std::make_unique<host::ContextOptions>(o);
      g_failed_message = e.what();
    }
    throw;
  }
  g_failed_options.reset();
  g_cache = s;
  return choice.session = s;
}

void forget(BackendChoice& choice) {
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  if (g_cache == choice.session) g_cache.reset();
  choice.session.reset();
}

// Runs `device` with the Vulkan backend, or `cpu`, as `choice` says; with auto a device Error
// falls back to `cpu` and is recorded in choice.note.
template <class Device, class Cpu>
auto dispatch_backend(BackendChoice& choice, Device&& device, Cpu&& cpu) -> decltype(cpu()) {
  choice.note.clear();
  choice.device_ms.clear();
  choice.chunks = 0;
  if (choice.requested != Backend::cpu) {
    try {
      auto session = acquire(choice);
      std::lock_guard<std::mutex> lock(session->run);
      choice.used = Backend::vulkan;
      choice.device_name = session->ctx->info.name;
      return device(*session->ctx);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::device) throw;
      forget(choice);
      if (choice.requested == Backend::vulkan) throw;
      choice.note = std::string(e.what()) + "; using the CPU path";
      choice.device_ms.clear();
    }
  }
  choice.used = Backend::cpu;
  choice.device_name = "cpu";
  return cpu();
}


}  // namespace

namespace detail {

void add_timings(BackendChoice& choice, const host::Recorder& rec) {
  for (const auto& [k, v] : rec.timings()) choice.device_ms[k] += v;
}

void run_backend(BackendChoice& choice, const std::function<void(host::Context&)>& device,
                 const std::function<void()>& cpu) {
  dispatch_backend(choice, [&](host::Context& ctx) { device(ctx); }, [&] { cpu(); });
}

uint32_t read_u32(const host::Buffer& b) {
  uint32_t v = 0;
  b.download(&v, 4);
  return v;
}

}  // namespace detail

std::vector<std::string> list_devices() {
  std::vector<std::string> names;
  try {
    host::ContextOptions o;
    o.forced = host::forced_failure_from_env();
    host::Context ctx(o);
    for (const auto& d : ctx.all_devices)
      names.push_back(std::to_string(d.index) + ": " + d.name + " (" + host::device_type_name(d.type) + ")");
  } catch (const Error&) {
  }
  return names;
}

}  // namespace ivmesh
