// Internals shared by the volume readers (one format per volume_<format>.cpp): sample types, byte
// sources (plain file ranges and bounded inflation), size validation and strict header numbers.
// Not part of the library's interface.
#pragma once
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/volume.hpp"
#include "io/gzip.hpp"
#include "io/volume_reader.hpp"

namespace ivmesh::detail {

enum class SampleType { u8, i8, u16, i16, u32, i32, f32, f64 };
size_t sample_size(SampleType t);
const char* sample_type_name(SampleType t);  // the canonical names of VolumeReadOptions::raw_type
std::optional<SampleType> sample_type_from_name(std::string_view name);
bool host_is_little();

// RAII FILE*; open_file throws input Errors for a missing file, a folder, or no permission.
struct FileCloser {
  void operator()(std::FILE* f) const { if (f) std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;
FilePtr open_file(const std::string& path);
uint64_t file_size(const std::string& path);  // input Error when missing or not a regular file
void seek(std::FILE* f, uint64_t offset, const std::string& name);

// A sequential source of sample bytes. read fills up to n bytes and returns fewer only at the end.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual size_t read(uint8_t* dst, size_t n) = 0;
  virtual bool truncated() const { return false; }  // compressed input cut off (for messages)
};
// Bytes [offset, offset + length) of `path`; the caller has checked the range against the size.
// `name` is what messages call the file (the header, for detached data); empty: `path`.
std::unique_ptr<ByteSource> file_source(const std::string& path, uint64_t offset, uint64_t length,
                                        const std::string& name = "");
// The inflated stream starting at `offset` of `path`.
std::unique_ptr<ByteSource> inflate_source(const std::string& path, uint64_t offset, ZFormat format,
                                           uint64_t compressed_limit = UINT64_MAX, const std::string& name = "");
// For detached data: input Error naming the header when the data file is missing or not a file.
void check_data_file(const std::string& header, const std::string& data_path);
// How messages name detached data: "header (data file D)", or just the header when attached.
std::string data_display_name(const std::string& header, const std::string& data_path);
// Reads and discards n bytes; input Error naming `name` and `what` if the source ends first.
void skip_bytes(ByteSource& src, uint64_t n, const std::string& name, const std::string& what);
// Reads exactly n bytes into a buffer (small reads such as a NIfTI header).
std::vector<uint8_t> read_exact(ByteSource& src, size_t n, const std::string& name, const std::string& what);

// Validates dims (positive, no overflow, float volume within the memory bound) and returns the
// sample count. `what` describes the origin of the dims for the message (e.g. "NRRD sizes").
uint64_t checked_sample_count(const std::array<int64_t, 3>& dims, SampleType t, const std::string& name,
                              uint64_t max_memory_bytes);
// Checks the uncompressed range [offset, offset + bytes) lies within the file.
void check_data_range(const std::string& name, const std::string& data_path, uint64_t offset,
                      uint64_t bytes, const std::string& what);

// Allocates vol.data (vol.dims already validated) and fills it from src, converting to float.
void read_samples(ByteSource& src, Volume& vol, SampleType t, bool big_endian, const std::string& name);
// NaN/Inf policy (refuse with count and first index, or replace with options.nan_as).
void apply_nonfinite_policy(Volume& vol, const VolumeReadOptions& options, const std::string& name,
                            VolumeFileInfo& info);

// Strict header numbers: the whole token must be a number; input Error naming file and field.
double header_double(std::string_view text, const std::string& name, const std::string& field);
int64_t header_int(std::string_view text, const std::string& name, const std::string& field);
// A header value fit for a one-line message: non-printable bytes as '?', at most 60 characters.
std::string shown(std::string_view s);
std::vector<std::string> split_ws(std::string_view s);
std::string trim(std::string_view s);
std::string lower(std::string_view s);
// `data` relative to the folder of `header` unless absolute.
std::string sibling_path(const std::string& header, const std::string& data);
// Reads the first up-to-`limit` bytes of a file (headers).
std::string read_prefix(const std::string& path, size_t limit);
// Columns of m (axis vectors) normalized, their lengths returned; input Error on a zero/non-finite one.
std::array<double, 3> normalize_columns(Mat3& m, const std::string& name, const std::string& field);

// The format readers.
Volume read_raw(const std::string& path, const VolumeReadOptions& o, bool gzipped, VolumeFileInfo& info);
Volume read_nrrd(const std::string& path, const VolumeReadOptions& o, VolumeFileInfo& info);
Volume read_metaimage(const std::string& path, const VolumeReadOptions& o, VolumeFileInfo& info);
Volume read_nifti(const std::string& path, const VolumeReadOptions& o, bool gzipped, VolumeFileInfo& info);

}  // namespace ivmesh::detail
