// zlib/gzip streams for the volume readers and writers. Inflation is pull-based and bounded: the
// caller asks for exactly the bytes it expects, so a decompression bomb can never make the reader
// produce (or allocate) more than the header promised; a stream that ends early reads short and
// the caller reports it. Faults are input Errors naming the file.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace ivmesh {

enum class ZFormat { zlib, gzip, auto_detect };  // auto_detect: zlib or gzip header

// Inflates a compressed stream read from `file` (already positioned at the stream's start).
// `compressed_limit` caps how many compressed bytes are consumed (UINT64_MAX: to end of file).
// The FILE stays owned by the caller.
class Inflater {
 public:
  Inflater(std::FILE* file, std::string name, ZFormat format, uint64_t compressed_limit = UINT64_MAX);
  ~Inflater();
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;

  // Fills dst with up to n bytes; returns fewer only when the stream (or the file) ended.
  size_t read(uint8_t* dst, size_t n);
  // After a short read: true when the compressed data itself was cut off (no end-of-stream mark).
  bool truncated() const { return truncated_; }

 private:
  bool refill();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::FILE* file_;
  std::string name_;
  uint64_t left_;
  bool finished_ = false, truncated_ = false, input_eof_ = false;
};

// Compresses `n` bytes into a gzip (mtime 0, so deterministic) or zlib stream written to `out`.
void deflate_to(std::ostream& out, const void* data, size_t n, ZFormat format, int level = 6);
// The same, into memory (for tests and small payloads).
std::vector<uint8_t> deflate_bytes(const void* data, size_t n, ZFormat format, int level = 6);

}  // namespace ivmesh
