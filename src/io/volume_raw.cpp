// Headerless raw volumes (.raw, .raw.gz, or any file with --raw): dims, sample type, endianness,
// spacing and a header byte count come from the options. Uncompressed files must be exactly
// header bytes + samples long, which catches wrong --dims/--type early.
#include <cmath>

#include "core/error.hpp"
#include "io/volume_detail.hpp"

namespace ivmesh::detail {

Volume read_raw(const std::string& path, const VolumeReadOptions& o, bool gzipped, VolumeFileInfo& info) {
  const uint64_t size = file_size(path);  // missing file first
  if (o.raw_dims[0] == 0 && o.raw_dims[1] == 0 && o.raw_dims[2] == 0)
    throw usage_error(path + ": raw data needs --dims X,Y,Z and --type T (a raw file has no header)");
  if (o.raw_type.empty())
    throw usage_error(path + ": raw data needs --type (uint8|int8|uint16|int16|uint32|int32|float32|float64)");
  const auto type = sample_type_from_name(o.raw_type);
  if (!type)
    throw usage_error(path + ": unsupported raw sample type '" + o.raw_type +
                      "' (expected uint8|int8|uint16|int16|uint32|int32|float32|float64)");
  if (o.raw_endian != "little" && o.raw_endian != "big")
    throw usage_error(path + ": raw endianness must be little or big, not '" + o.raw_endian + "'");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(o.raw_spacing[a]) || !(o.raw_spacing[a] > 0))
      throw usage_error(path + ": raw spacing must be positive");

  Volume v;
  v.dims = o.raw_dims;
  const uint64_t n = checked_sample_count(v.dims, *type, path, o.max_memory_bytes);
  const uint64_t bytes = n * sample_size(*type);
  v.spacing = o.raw_spacing;
  info.format = "raw";
  info.endian = sample_size(*type) > 1 ? o.raw_endian : "little";
  info.data_file = path;
  info.data_offset = o.raw_header_bytes;
  const bool big = o.raw_endian == "big";
  if (!gzipped) {
    info.encoding = "raw";
    const std::string desc = std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                             std::to_string(v.dims[2]) + " " + o.raw_type;
    if (o.raw_header_bytes > size || size - o.raw_header_bytes != bytes)
      throw input_error(path + ": file size " + std::to_string(size) + " bytes does not match " + desc + " (" +
                        std::to_string(bytes) + " bytes) after " + std::to_string(o.raw_header_bytes) +
                        " header bytes; check --dims, --type and --header-bytes");
    auto src = file_source(path, o.raw_header_bytes, bytes);
    read_samples(*src, v, *type, big, path);
  } else {
    info.encoding = "gzip";
    auto src = inflate_source(path, 0, ZFormat::auto_detect);
    skip_bytes(*src, o.raw_header_bytes, path, "header bytes");
    read_samples(*src, v, *type, big, path);
  }
  return v;
}

}  // namespace ivmesh::detail
