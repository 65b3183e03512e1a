#include "io/gzip.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <sstream>

#include "core/error.hpp"

namespace ivmesh {

namespace {
constexpr size_t kInChunk = 1 << 18;

int window_bits(ZFormat f) {
  switch (f) {
    case ZFormat::zlib: return MAX_WBITS;
    case ZFormat::gzip: return 16 + MAX_WBITS;
    case ZFormat::auto_detect: return 32 + MAX_WBITS;
  }
  return MAX_WBITS;
}
}  // namespace

struct Inflater::Impl {
  z_stream zs{};
  std::vector<uint8_t> in;
  bool initialized = false;
  ZFormat format = ZFormat::auto_detect;
};

Inflater::Inflater(std::FILE* file, std::string name, ZFormat format, uint64_t compressed_limit)
    : impl_(std::make_unique<Impl>()), file_(file), name_(std::move(name)), left_(compressed_limit) {
  impl_->in.resize(kInChunk);
  impl_->format = format;
  if (inflateInit2(&impl_->zs, window_bits(format)) != Z_OK)
    throw resource_error(name_ + ": cannot initialize zlib");
  impl_->initialized = true;
}

Inflater::~Inflater() {
  if (impl_ && impl_->initialized) inflateEnd(&impl_->zs);
}

bool Inflater::refill() {
  if (input_eof_ || left_ == 0) {
    input_eof_ = true;
    return false;
  }
  const size_t want = size_t(std::min<uint64_t>(kInChunk, left_));
  const size_t got = std::fread(impl_->in.data(), 1, want, file_);
  if (got == 0) {
    if (std::ferror(file_)) throw input_error(name_ + ": read error in compressed data");
    input_eof_ = true;
    return false;
  }
  left_ -= got;
  impl_->zs.next_in = impl_->in.data();
  impl_->zs.avail_in = uInt(got);
  return true;
}

size_t Inflater::read(uint8_t* dst, size_t n) {
  z_stream& zs = impl_->zs;
  size_t done = 0;
  while (done < n && !finished_) {
    if (zs.avail_in == 0 && !refill()) {
      truncated_ = true;  // input ended without an end-of-stream mark
      finished_ = true;
      break;
    }
    const size_t want = std::min<size_t>(n - done, size_t(1) << 30);
    zs.next_out = dst + done;
    zs.avail_out = uInt(want);
    const int rc = inflate(&zs, Z_NO_FLUSH);
    done += want - zs.avail_out;
    if (rc == Z_STREAM_END) {
      // A gzip file may hold several members back to back; continue only into another gzip member.
      if (done < n && impl_->format != ZFormat::zlib) {
        if (zs.avail_in == 0) refill();
        if (zs.avail_in >= 2 && zs.next_in[0] == 0x1f && zs.next_in[1] == 0x8b) {
          inflateReset(&zs);
          continue;
        }
      }
      finished_ = true;
    } else if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_STREAM_ERROR) {
      throw input_error(name_ + ": compressed data is corrupt (zlib: " + (zs.msg ? zs.msg : "bad data") + ")");
    } else if (rc == Z_MEM_ERROR) {
      throw resource_error(name_ + ": out of memory while decompressing");
    } else if (rc == Z_BUF_ERROR) {
      // No progress possible: needs more input (handled at the loop top) or output is full.
      if (zs.avail_in != 0 && zs.avail_out != 0)
        throw input_error(name_ + ": compressed data is corrupt (zlib made no progress)");
    }
  }
  return done;
}

namespace {
template <class Sink>
void deflate_impl(const void* data, size_t n, ZFormat format, int level, Sink&& sink) {
  z_stream zs{};
  const int wb = format == ZFormat::gzip ? 16 + MAX_WBITS : MAX_WBITS;
  if (deflateInit2(&zs, level, Z_DEFLATED, wb, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw resource_error("cannot initialize zlib for compression");
  std::vector<uint8_t> out(kInChunk);
  const uint8_t* p = static_cast<const uint8_t*>(data);
  size_t left = n;
  int rc = Z_OK;
  do {
    const size_t take = std::min<size_t>(left, size_t(1) << 30);
    zs.next_in = const_cast<uint8_t*>(p);
    zs.avail_in = uInt(take);
    p += take;
    left -= take;
    const int flush = left == 0 ? Z_FINISH : Z_NO_FLUSH;
    do {
      zs.next_out = out.data();
      zs.avail_out = uInt(out.size());
      rc = deflate(&zs, flush);
      if (rc == Z_STREAM_ERROR) {
        deflateEnd(&zs);
        throw internal_error("zlib deflate failed");
      }
      sink(out.data(), out.size() - zs.avail_out);
    } while (zs.avail_out == 0);
  } while (left > 0 || rc != Z_STREAM_END);
  deflateEnd(&zs);
}
}  // namespace

void deflate_to(std::ostream& out, const void* data, size_t n, ZFormat format, int level) {
  deflate_impl(data, n, format, level, [&](const uint8_t* b, size_t k) {
    out.write(reinterpret_cast<const char*>(b), std::streamsize(k));
  });
}

std::vector<uint8_t> deflate_bytes(const void* data, size_t n, ZFormat format, int level) {
  std::vector<uint8_t> result;
  deflate_impl(data, n, format, level, [&](const uint8_t* b, size_t k) { result.insert(result.end(), b, b + k); });
  return result;
}

}  // namespace ivmesh
