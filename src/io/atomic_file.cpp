#include "io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"

namespace ivmesh {

namespace {

// The open temporaries, in fixed storage a signal handler may read: a slot's path is complete
// before its state turns `ready`, and the file is created only after that, so the handler never
// misses a file nor reads a half-written name.
enum SlotState : int { kFree, kClaimed, kReady };
constexpr int kSlots = 64;
constexpr size_t kPathMax = 4096;
struct Slot {
  std::atomic<int> state{kFree};
  char path[kPathMax];
};
Slot g_slots[kSlots];

int register_temporary(const std::string& temp) {
  if (temp.size() >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!g_slots[i].state.compare_exchange_strong(expected, kClaimed)) continue;
    std::memcpy(g_slots[i].path, temp.c_str(), temp.size() + 1);
    g_slots[i].state.store(kReady, std::memory_order_release);
    return i;
  }
  return -1;  // more than kSlots files open at once: not tracked (never happens in ivmesh)
}

void release_temporary(int slot) {
  if (slot >= 0) g_slots[slot].state.store(kFree, std::memory_order_release);
}

}  // namespace

int remove_open_temporaries() noexcept {
  int removed = 0;
  for (auto& s : g_slots)
    if (s.state.load(std::memory_order_acquire) == kReady && ::unlink(s.path) == 0) ++removed;
  return removed;
}

AtomicFile::AtomicFile(std::string path, bool binary) : path_(std::move(path)) {
  static std::atomic<unsigned> counter{0};
  const auto slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  temp_ = dir + "." + base + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  slot_ = register_temporary(temp_);
  out_.open(temp_, binary ? std::ios::out | std::ios::binary | std::ios::trunc : std::ios::out | std::ios::trunc);
  if (!out_) {
    const std::string why = std::strerror(errno);
    release_temporary(slot_);
    slot_ = -1;
    throw resource_error(path_ + ": cannot open for writing (" + why + ")");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temp_.c_str());
  }
  release_temporary(slot_);
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = bool(out_);
  out_.close();
  if (!ok || out_.fail()) {
    std::remove(temp_.c_str());
    committed_ = true;
    throw resource_error(path_ + ": write failed (disk full?)");
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temp_.c_str());
    committed_ = true;
    throw resource_error(path_ + ": cannot move the finished file into place (" + why + ")");
  }
  committed_ = true;
}

}  // namespace ivmesh
