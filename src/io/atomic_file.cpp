#include "io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"

namespace ivmesh {

AtomicFile::AtomicFile(std::string path, bool binary) : path_(std::move(path)) {
  static std::atomic<unsigned> counter{0};
  const auto slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  temp_ = dir + "." + base + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  out_.open(temp_, binary ? std::ios::out | std::ios::binary | std::ios::trunc : std::ios::out | std::ios::trunc);
  if (!out_) throw resource_error(path_ + ": cannot open for writing (" + std::strerror(errno) + ")");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temp_.c_str());
  }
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
