// Internals shared by the mesh writers and readers (not part of the public interface): a buffered
// output sink with fast number formatting, a bounds-checked text tokenizer, and the per-format
// entry points that mesh_writer.cpp / mesh_reader.cpp dispatch to by extension.
#pragma once
#include <charconv>
#include <cstdint>
#include <cstring>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "core/error.hpp"
#include "core/mesh.hpp"
#include "io/mesh_writer.hpp"

namespace ivmesh::detail {

// Collects output in a large buffer and hands it to the stream in big writes. Numbers go through
// std::to_chars: integers exactly, doubles in their shortest round-trip form.
class OutBuf {
 public:
  explicit OutBuf(std::ostream& os) : os_(os) { buf_.reserve(kCap + 64); }
  OutBuf(const OutBuf&) = delete;
  OutBuf& operator=(const OutBuf&) = delete;

  OutBuf& put(std::string_view s) {
    if (buf_.size() + s.size() > kCap) flush();
    if (s.size() > kCap) {
      os_.write(s.data(), std::streamsize(s.size()));
      flushed_ += s.size();
    } else {
      buf_.append(s);
    }
    return *this;
  }
  OutBuf& put(char c) {
    if (buf_.size() >= kCap) flush();
    buf_.push_back(c);
    return *this;
  }
  OutBuf& raw(const void* p, size_t n) { return put(std::string_view(static_cast<const char*>(p), n)); }
  template <class T>
  OutBuf& pod(const T& v) {
    return raw(&v, sizeof v);
  }
  OutBuf& num(double v) { return fmt(v); }
  OutBuf& num(float v) { return fmt(v); }
  OutBuf& num(int64_t v) { return fmt(v); }
  OutBuf& num(uint64_t v) { return fmt(v); }
  OutBuf& num(int32_t v) { return fmt(v); }
  OutBuf& num(uint32_t v) { return fmt(v); }
  // Flushes into the stream (the stream's own state is checked by AtomicFile::commit).
  void flush() {
    if (!buf_.empty()) os_.write(buf_.data(), std::streamsize(buf_.size()));
    flushed_ += buf_.size();
    buf_.clear();
  }
  // Bytes put so far: the position in the file of the next byte.
  uint64_t tell() const { return flushed_ + buf_.size(); }
  // Overwrites n bytes at an earlier position (e.g. a size known only after the data), then goes on
  // at the end.
  void patch(uint64_t at, const void* p, size_t n) {
    flush();
    os_.seekp(std::streamoff(at));
    os_.write(static_cast<const char*>(p), std::streamsize(n));
    os_.seekp(0, std::ios::end);
  }

 private:
  template <class T>
  OutBuf& fmt(T v) {
    if (buf_.size() + 40 > kCap) flush();
    char tmp[40];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, size_t(r.ptr - tmp));
    return *this;
  }
  static constexpr size_t kCap = size_t(1) << 20;
  std::ostream& os_;
  std::string buf_;
  uint64_t flushed_ = 0;
};

// Lower-case extension including the dot (".vtu"), or "" when there is none.
std::string lower_extension(const std::string& path);

// The whole file in memory (not zero-filled first: these files reach hundreds of MB). Throws input
// Error naming the file when it cannot be opened or read.
struct FileBytes {
  std::unique_ptr<char[]> bytes;
  size_t size = 0;
  std::string_view view() const { return {bytes.get(), size}; }
};
FileBytes read_whole_file(const std::string& path);

// "FILE: element N refers to vertex M, but there are only K vertices" (+ " (where)" if given), with
// N and M in the file's own numbering.
[[noreturn]] void throw_bad_vertex(const std::string& path, uint64_t element, int64_t vertex, size_t nverts,
                                   const std::string& where = "");

// Whitespace-separated tokens over an in-memory text with line tracking; every fault is an input
// Error "FILE: line N: ...".
class Tokenizer {
 public:
  Tokenizer(const std::string& path, std::string_view text, char comment = 0)
      : path_(path), text_(text), comment_(comment) {}

  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  // Next token; throws if none is left (`what` says what was expected).
  std::string_view next(const char* what) {
    skip_space();
    if (pos_ >= text_.size()) fail(std::string("unexpected end of file, expected ") + what);
    const size_t b = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(b, pos_ - b);
  }
  std::string_view peek() {
    skip_space();
    size_t e = pos_;
    while (e < text_.size() && !is_space(text_[e])) ++e;
    return text_.substr(pos_, e - pos_);
  }
  int64_t integer(const char* what) {
    const auto t = next(what);
    int64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail(std::string("expected ") + what + " (an integer), found '" + std::string(t.substr(0, 40)) + "'");
    return v;
  }
  // A count that must fit in the rest of the file at `min_bytes_each` bytes per item, so a corrupt
  // count never triggers a huge allocation.
  size_t count(const char* what, size_t min_bytes_each) {
    const int64_t v = integer(what);
    if (v < 0) fail(std::string(what) + " is negative");
    const size_t left = text_.size() - pos_;
    if (min_bytes_each > 0 && uint64_t(v) > left / min_bytes_each + 1)
      fail(std::string(what) + " " + std::to_string(v) + " is more than the file can hold");
    return size_t(v);
  }
  double real(const char* what) {
    const auto t = next(what);
    double v = 0;
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (b != e && *b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    if (r.ec == std::errc::result_out_of_range) fail(std::string(what) + " out of range");
    if (r.ec != std::errc() || r.ptr != e)
      fail(std::string("expected ") + what + " (a number), found '" + std::string(t.substr(0, 40)) + "'");
    return v;
  }
  // Skips the rest of the current line.
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
  // The rest of the current line, trimmed.
  std::string_view rest_of_line() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r')) ++pos_;
    const size_t b = pos_;
    skip_line();
    size_t e = pos_;
    while (e > b && (text_[e - 1] == ' ' || text_[e - 1] == '\t' || text_[e - 1] == '\r')) --e;
    return text_.substr(b, e - b);
  }
  [[noreturn]] void fail(const std::string& msg) const {
    size_t line = 1;
    for (size_t i = 0; i < pos_ && i < text_.size(); ++i) line += text_[i] == '\n';
    throw input_error(path_ + ": line " + std::to_string(line) + ": " + msg);
  }
  size_t remaining() const { return text_.size() - pos_; }
  const std::string& path() const { return path_; }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v'; }
  void skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (is_space(c)) {
        ++pos_;
      } else if (comment_ && c == comment_) {
        skip_line();
      } else {
        break;
      }
    }
  }
  const std::string& path_;
  std::string_view text_;
  size_t pos_ = 0;
  char comment_;
};

// Writers (each opens its own AtomicFile).
void write_vtu(const std::string& path, const Mesh& mesh, const MeshWriteOptions& options);
void write_msh(const std::string& path, const Mesh& mesh);
void write_medit(const std::string& path, const Mesh& mesh);
void write_abaqus(const std::string& path, const Mesh& mesh);
void write_off(const std::string& path, const Mesh& mesh);
void write_stl(const std::string& path, const Mesh& mesh);
void write_ply(const std::string& path, const Mesh& mesh, const MeshWriteOptions& options);
void write_obj(const std::string& path, const Mesh& mesh);
void write_xdmf(const std::string& path, const Mesh& mesh);

// Readers.
Mesh read_vtu(const std::string& path);
Mesh read_msh(const std::string& path);
Mesh read_medit(const std::string& path);

}  // namespace ivmesh::detail
