// Shared plumbing of the libFuzzer targets (fuzz/fuzz_*.cpp, built by IVMESH_FUZZ=ON, run by
// tools/fuzz.sh). The readers take paths, so each input is written to a per-process scratch folder
// (in $TMPDIR, else /dev/shm, else /tmp) under a name with the extension being fuzzed, and the
// reader is called on it. An ivmesh::Error is the expected answer to a bad file; any other
// exception escapes to libFuzzer (reported as a crash), as do sanitizer reports and timeouts.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "io/gzip.hpp"
#include "io/mesh_reader.hpp"
#include "io/volume_reader.hpp"

namespace ivmesh_fuzz {

// The per-process scratch folder, created once and removed at exit.
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    std::string base;
    if (const char* t = std::getenv("TMPDIR"); t && *t) base = t;
    else if (std::filesystem::is_directory("/dev/shm")) base = "/dev/shm";
    else base = "/tmp";
    std::string d = base + "/ivmesh_fuzz_" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    static std::string keep = d;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return d;
  }();
  return dir;
}

// Writes bytes to scratch_dir()/name and returns the path.
inline std::string put(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  f.close();
  return path;
}
inline std::string put(const std::string& name, std::string_view s) {
  return put(name, reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

// Small memory bound so a header announcing a huge volume is refused (as it must be) rather than
// exhausting libFuzzer's -rss_limit_mb; real allocation bugs still show as ASan/RSS reports.
inline ivmesh::VolumeReadOptions volume_options() {
  ivmesh::VolumeReadOptions o;
  o.max_memory_bytes = 16u << 20;  // 16 MiB: 4M samples
  return o;
}

// Calls the volume reader; only ivmesh::Error is an acceptable failure.
inline void read_volume_file(const std::string& path, const ivmesh::VolumeReadOptions& o) {
  try {
    ivmesh::VolumeFileInfo info;
    const ivmesh::Volume v = ivmesh::read_volume(path, o, &info);
    (void)v;
  } catch (const ivmesh::Error&) {
  }
}
inline void read_mesh_file(const std::string& path) {
  try {
    const ivmesh::Mesh m = ivmesh::read_mesh(path);
    (void)m;
  } catch (const ivmesh::Error&) {
  }
}

// Detached formats: the input is "header MARK data", split at the first marker byte 0xFF (header
// text never holds it); no marker means an empty data file. The header names the data file
// `data.raw` (seeds do; the fuzzer may change it).
constexpr uint8_t kSplitMarker = 0xFF;
inline void split_detached(const uint8_t* data, size_t size, std::string_view* header, std::string_view* payload) {
  const auto* p = static_cast<const uint8_t*>(std::memchr(data, kSplitMarker, size));
  const size_t h = p ? size_t(p - data) : size;
  *header = std::string_view(reinterpret_cast<const char*>(data), h);
  *payload = p ? std::string_view(reinterpret_cast<const char*>(data) + h + 1, size - h - 1) : std::string_view();
}

}  // namespace ivmesh_fuzz
