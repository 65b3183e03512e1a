// Dispatch by extension and the helpers shared by all volume formats (see volume_detail.hpp).
#include "io/volume_reader.hpp"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "io/volume_detail.hpp"

namespace ivmesh {

namespace fs = std::filesystem;

uint64_t default_max_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return uint64_t(4) << 30;  // unknown: 4 GiB
  return uint64_t(pages) * uint64_t(page) / 2;
}

namespace detail {

size_t sample_size(SampleType t) {
  switch (t) {
    case SampleType::u8: case SampleType::i8: return 1;
    case SampleType::u16: case SampleType::i16: return 2;
    case SampleType::u32: case SampleType::i32: case SampleType::f32: return 4;
    case SampleType::f64: return 8;
  }
  return 1;
}

const char* sample_type_name(SampleType t) {
  switch (t) {
    case SampleType::u8: return "uint8";
    case SampleType::i8: return "int8";
    case SampleType::u16: return "uint16";
    case SampleType::i16: return "int16";
    case SampleType::u32: return "uint32";
    case SampleType::i32: return "int32";
    case SampleType::f32: return "float32";
    case SampleType::f64: return "float64";
  }
  return "?";
}

std::optional<SampleType> sample_type_from_name(std::string_view n) {
  static const std::pair<const char*, SampleType> names[] = {
      {"uint8", SampleType::u8},   {"int8", SampleType::i8},    {"uint16", SampleType::u16},
      {"int16", SampleType::i16},  {"uint32", SampleType::u32}, {"int32", SampleType::i32},
      {"float32", SampleType::f32}, {"float64", SampleType::f64}};
  for (const auto& [s, t] : names)
    if (n == s) return t;
  return std::nullopt;
}

bool host_is_little() { return std::endian::native == std::endian::little; }

FilePtr open_file(const std::string& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw input_error(path + ": no such file");
  if (fs::is_directory(st)) throw input_error(path + ": is a directory, not a volume file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw input_error(path + ": cannot open (" + std::strerror(errno) + ")");
  return FilePtr(f);
}

uint64_t file_size(const std::string& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw input_error(path + ": no such file");
  if (fs::is_directory(st)) throw input_error(path + ": is a directory, not a volume file");
  if (!fs::is_regular_file(st)) throw input_error(path + ": not a regular file");
  const auto n = fs::file_size(path, ec);
  if (ec) throw input_error(path + ": cannot get the file size (" + ec.message() + ")");
  return uint64_t(n);
}

void seek(std::FILE* f, uint64_t offset, const std::string& name) {
  if (offset > uint64_t(std::numeric_limits<off_t>::max()) || ::fseeko(f, off_t(offset), SEEK_SET) != 0)
    throw input_error(name + ": cannot seek to byte " + std::to_string(offset));
}

namespace {

FilePtr open_named(const std::string& path, const std::string& name) {
  try {
    return open_file(path);
  } catch (const Error& e) {
    if (name == path) throw;
    throw input_error(name + ": " + e.what());
  }
}

class FileSource final : public ByteSource {
 public:
  FileSource(const std::string& path, uint64_t offset, uint64_t length, const std::string& name)
      : f_(open_named(path, name)), left_(length) {
    seek(f_.get(), offset, name);
  }
  size_t read(uint8_t* dst, size_t n) override {
    const size_t want = size_t(std::min<uint64_t>(n, left_));
    size_t done = 0;
    while (done < want) {
      const size_t got = std::fread(dst + done, 1, want - done, f_.get());
      if (got == 0) break;
      done += got;
    }
    left_ -= done;
    return done;
  }

 private:
  FilePtr f_;
  uint64_t left_;
};

class InflateSource final : public ByteSource {
 public:
  InflateSource(const std::string& path, uint64_t offset, ZFormat format, uint64_t limit, const std::string& name)
      : f_(open_named(path, name)) {
    seek(f_.get(), offset, name);
    inflater_ = std::make_unique<Inflater>(f_.get(), name, format, limit);
  }
  size_t read(uint8_t* dst, size_t n) override { return inflater_->read(dst, n); }
  bool truncated() const override { return inflater_->truncated(); }

 private:
  FilePtr f_;
  std::unique_ptr<Inflater> inflater_;
};

std::string short_read_message(const ByteSource& src, const std::string& name, const std::string& what,
                               uint64_t got, uint64_t want) {
  std::string m = name + ": " + what + " ends after " + std::to_string(got) + " of " + std::to_string(want) +
                  " bytes (";
  m += src.truncated() ? "compressed data is truncated)" : "truncated data, or the header's sizes are wrong)";
  return m;
}

}  // namespace

std::unique_ptr<ByteSource> file_source(const std::string& path, uint64_t offset, uint64_t length,
                                        const std::string& name) {
  return std::make_unique<FileSource>(path, offset, length, name.empty() ? path : name);
}

std::unique_ptr<ByteSource> inflate_source(const std::string& path, uint64_t offset, ZFormat format,
                                           uint64_t compressed_limit, const std::string& name) {
  return std::make_unique<InflateSource>(path, offset, format, compressed_limit, name.empty() ? path : name);
}

void check_data_file(const std::string& header, const std::string& data_path) {
  std::error_code ec;
  const auto st = fs::status(data_path, ec);
  if (ec || !fs::exists(st)) throw input_error(header + ": data file " + data_path + ": no such file");
  if (!fs::is_regular_file(st)) throw input_error(header + ": data file " + data_path + " is not a regular file");
}

std::string data_display_name(const std::string& header, const std::string& data_path) {
  return data_path == header ? header : header + " (data file " + data_path + ")";
}

void skip_bytes(ByteSource& src, uint64_t n, const std::string& name, const std::string& what) {
  std::vector<uint8_t> buf(size_t(std::min<uint64_t>(n, 1 << 16)));
  uint64_t done = 0;
  while (done < n) {
    const size_t want = size_t(std::min<uint64_t>(n - done, buf.size()));
    const size_t got = src.read(buf.data(), want);
    done += got;
    if (got < want) throw input_error(short_read_message(src, name, what, done, n));
  }
}

std::vector<uint8_t> read_exact(ByteSource& src, size_t n, const std::string& name, const std::string& what) {
  std::vector<uint8_t> buf(n);
  const size_t got = src.read(buf.data(), n);
  if (got < n) throw input_error(short_read_message(src, name, what, got, n));
  return buf;
}

uint64_t checked_sample_count(const std::array<int64_t, 3>& dims, SampleType t, const std::string& name,
                              uint64_t max_memory_bytes) {
  (void)t;
  for (int a = 0; a < 3; ++a)
    if (dims[a] <= 0)
      throw input_error(name + ": size " + std::to_string(dims[a]) + " of axis " + std::to_string(a) +
                        " is not positive (dims " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
                        "x" + std::to_string(dims[2]) + ")");
  const std::string dims_text =
      std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]);
  uint64_t n = 0, bytes = 0;
  if (__builtin_mul_overflow(uint64_t(dims[0]), uint64_t(dims[1]), &n) ||
      __builtin_mul_overflow(n, uint64_t(dims[2]), &n) || __builtin_mul_overflow(n, uint64_t(8), &bytes) ||
      n > uint64_t(std::numeric_limits<int64_t>::max()) / 8)
    throw input_error(name + ": dims " + dims_text + " overflow (the sample count does not fit in 64 bits)");
  bytes = n * sizeof(float);
  const uint64_t bound = max_memory_bytes ? max_memory_bytes : default_max_memory_bytes();
  if (bytes > bound)
    throw input_error(name + ": a " + dims_text + " volume needs " + std::to_string(bytes) +
                      " bytes of memory, more than the limit of " + std::to_string(bound) +
                      " bytes (raise it with --max-memory)");
  return n;
}

void check_data_range(const std::string& name, const std::string& data_path, uint64_t offset, uint64_t bytes,
                      const std::string& what) {
  const uint64_t size = file_size(data_path);
  const std::string where = data_path == name ? std::string() : " (data file " + data_path + ")";
  if (offset > size || size - offset < bytes)
    throw input_error(name + ": data is truncated" + where + ": " + what + " needs " + std::to_string(bytes) +
                      " bytes from offset " + std::to_string(offset) + " but the file has only " +
                      std::to_string(offset > size ? 0 : size - offset));
}

namespace {

template <class T>
void convert(const uint8_t* in, size_t n, bool swap, float* out) {
  for (size_t i = 0; i < n; ++i) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, in + i * sizeof(T), sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    out[i] = static_cast<float>(v);
  }
}

void convert_any(SampleType t, const uint8_t* in, size_t n, bool swap, float* out) {
  switch (t) {
    case SampleType::u8: convert<uint8_t>(in, n, false, out); break;
    case SampleType::i8: convert<int8_t>(in, n, false, out); break;
    case SampleType::u16: convert<uint16_t>(in, n, swap, out); break;
    case SampleType::i16: convert<int16_t>(in, n, swap, out); break;
    case SampleType::u32: convert<uint32_t>(in, n, swap, out); break;
    case SampleType::i32: convert<int32_t>(in, n, swap, out); break;
    case SampleType::f32: convert<float>(in, n, swap, out); break;
    case SampleType::f64: convert<double>(in, n, swap, out); break;
  }
}

}  // namespace

void read_samples(ByteSource& src, Volume& vol, SampleType t, bool big_endian, const std::string& name) {
  const size_t es = sample_size(t);
  const size_t n = vol.size();
  // Reserve (address space only) and grow chunk by chunk, so a compressed stream that ends early
  // costs only the bytes it really held. The up-front reservation is capped at the default memory
  // bound (half the RAM): a header claiming more (allowed by a raised --max-memory) on a short
  // compressed stream must end in "truncated", not in a failed 32 GB reservation; past the cap the
  // storage grows geometrically.
  vol.data.clear();
  vol.data.reserve(size_t(std::min<uint64_t>(n, default_max_memory_bytes() / sizeof(float))));
  vol.sample_type = sample_type_name(t);
  const bool swap = es > 1 && big_endian == host_is_little();
  const size_t per_chunk = std::max<size_t>(1, (size_t(1) << 20) / es);
  std::vector<uint8_t> buf(std::min(n, per_chunk) * es);
  size_t done = 0;
  while (done < n) {
    const size_t k = std::min(n - done, per_chunk);
    const size_t got = src.read(buf.data(), k * es);
    if (got < k * es)
      throw input_error(short_read_message(src, name, "sample data", uint64_t(done) * es + got, uint64_t(n) * es));
    if (done + k > vol.data.capacity()) vol.data.reserve(std::min(n, std::max(done + k, 2 * vol.data.capacity())));
    vol.data.resize(done + k);
    convert_any(t, buf.data(), k, swap, vol.data.data() + done);
    done += k;
  }
}

void apply_nonfinite_policy(Volume& vol, const VolumeReadOptions& options, const std::string& name,
                            VolumeFileInfo& info) {
  uint64_t count = 0;
  size_t first = 0;
  for (size_t i = 0; i < vol.data.size(); ++i) {
    if (!std::isfinite(vol.data[i])) {
      if (count++ == 0) first = i;
      if (options.nan_as) vol.data[i] = *options.nan_as;
    }
  }
  if (count == 0) return;
  if (options.nan_as) {
    info.replaced_nonfinite = count;
    return;
  }
  const size_t nx = size_t(vol.dims[0]), ny = size_t(vol.dims[1]);
  const size_t i = first % nx, j = (first / nx) % ny, k = first / (nx * ny);
  throw input_error(name + ": " + std::to_string(count) + " sample" + (count == 1 ? " is" : "s are") +
                    " NaN or infinite (first at index " + std::to_string(first) + " = (" + std::to_string(i) + "," +
                    std::to_string(j) + "," + std::to_string(k) + ")); use --nan-as VALUE to replace them");
}

double header_double(std::string_view text, const std::string& name, const std::string& field) {
  const std::string s = trim(text);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw input_error(name + ": malformed number '" + shown(s) + "' in " + field);
  return v;
}

int64_t header_int(std::string_view text, const std::string& name, const std::string& field) {
  const std::string s = trim(text);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw input_error(name + ": malformed integer '" + shown(s) + "' in " + field);
  return int64_t(v);
}

std::string shown(std::string_view s) {
  std::string r;
  for (const char c : s.substr(0, 60)) r += (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) ? '?' : c;
  if (s.size() > 60) r += "...";
  return r;
}

std::vector<std::string> split_ws(std::string_view s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i) out.emplace_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = char(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::string sibling_path(const std::string& header, const std::string& data) {
  const fs::path d(data);
  if (d.is_absolute()) return data;
  const fs::path dir = fs::path(header).parent_path();
  return dir.empty() ? data : (dir / d).string();
}

std::string read_prefix(const std::string& path, size_t limit) {
  FilePtr f = open_file(path);
  std::string s(limit, '\0');
  size_t done = 0;
  while (done < limit) {
    const size_t got = std::fread(s.data() + done, 1, limit - done, f.get());
    if (got == 0) break;
    done += got;
  }
  if (std::ferror(f.get())) throw input_error(path + ": read error");
  s.resize(done);
  return s;
}

std::array<double, 3> normalize_columns(Mat3& m, const std::string& name, const std::string& field) {
  std::array<double, 3> len{};
  for (int c = 0; c < 3; ++c) {
    const double l = std::sqrt(m[0][c] * m[0][c] + m[1][c] * m[1][c] + m[2][c] * m[2][c]);
    if (!std::isfinite(l) || !(l > 0))
      throw input_error(name + ": " + field + ": axis " + std::to_string(c) + " has zero or non-finite length");
    for (int r = 0; r < 3; ++r) m[r][c] /= l;
    len[c] = l;
  }
  return len;
}

}  // namespace detail

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Volume read_volume(const std::string& path, const VolumeReadOptions& options) {
  return read_volume(path, options, nullptr);
}

Volume read_volume(const std::string& path, const VolumeReadOptions& options, VolumeFileInfo* info_out) {
  VolumeFileInfo info;
  const std::string name = detail::lower(std::filesystem::path(path).filename().string());
  Volume v;
  if (options.force_raw) {
    v = detail::read_raw(path, options, ends_with(name, ".gz"), info);
  } else if (ends_with(name, ".raw")) {
    v = detail::read_raw(path, options, false, info);
  } else if (ends_with(name, ".raw.gz")) {
    v = detail::read_raw(path, options, true, info);
  } else if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) {
    v = detail::read_nrrd(path, options, info);
  } else if (ends_with(name, ".mhd") || ends_with(name, ".mha")) {
    v = detail::read_metaimage(path, options, info);
  } else if (ends_with(name, ".nii")) {
    v = detail::read_nifti(path, options, false, info);
  } else if (ends_with(name, ".nii.gz")) {
    v = detail::read_nifti(path, options, true, info);
  } else {
    detail::file_size(path);  // a missing file is reported as missing first
    const auto dot = name.find_last_of('.');
    std::string ext = "(none)";
    if (dot != std::string::npos) {
      ext.assign(1, '\'');
      ext.append(name, dot, std::string::npos);
      ext.push_back('\'');
    }
    throw input_error(path + ": unknown volume file extension " + ext +
                      " (expected .nrrd, .nhdr, .mhd, .mha, .nii, .nii.gz, .raw or .raw.gz; use --raw for headerless data)");
  }
  detail::apply_nonfinite_policy(v, options, path, info);
  if (info_out) *info_out = info;
  return v;
}

}  // namespace ivmesh
