// MetaImage reader: .mha (data after the header, ElementDataFile = LOCAL) and .mhd (data in
// ElementDataFile, relative to the header's folder, or LOCAL). Keys (case-insensitive): NDims (3),
// DimSize, ElementType (MET_UCHAR, MET_CHAR, MET_USHORT, MET_SHORT, MET_UINT, MET_INT, MET_FLOAT,
// MET_DOUBLE), ElementSpacing (else ElementSize, else 1), Offset/Position/Origin,
// TransformMatrix/Rotation/Orientation (row-major; MetaImage stores the axis vectors as rows, so
// direction column c = row c of the matrix), BinaryDataByteOrderMSB/ElementByteOrderMSB,
// CompressedData (a zlib stream; CompressedDataSize optional), HeaderSize (bytes to skip in a
// detached data file; -1 = data at its end), ElementNumberOfChannels (1), AnatomicalOrientation
// (recorded only). ElementDataFile ends the header.
#include <cmath>

#include "core/error.hpp"
#include "io/volume_detail.hpp"

namespace ivmesh::detail {

namespace {

constexpr size_t kMaxHeader = 1 << 20;

std::optional<SampleType> met_type(const std::string& t) {
  static const std::pair<const char*, SampleType> names[] = {
      {"MET_UCHAR", SampleType::u8},  {"MET_CHAR", SampleType::i8},   {"MET_USHORT", SampleType::u16},
      {"MET_SHORT", SampleType::i16}, {"MET_UINT", SampleType::u32},  {"MET_INT", SampleType::i32},
      {"MET_FLOAT", SampleType::f32}, {"MET_DOUBLE", SampleType::f64}};
  for (const auto& [s, ty] : names)
    if (t == s) return ty;
  return std::nullopt;
}

bool met_bool(const std::string& v, const std::string& name, const std::string& key) {
  const std::string l = lower(v);
  if (l == "true" || l == "1" || l == "yes") return true;
  if (l == "false" || l == "0" || l == "no") return false;
  throw input_error(name + ": MetaImage " + key + " must be True or False, not '" + shown(v) + "'");
}

std::vector<double> met_numbers(const std::string& v, size_t count, const std::string& name, const std::string& key) {
  const auto parts = split_ws(v);
  if (parts.size() != count)
    throw input_error(name + ": MetaImage " + key + " needs " + std::to_string(count) + " numbers, got " +
                      std::to_string(parts.size()));
  std::vector<double> out;
  for (const auto& p : parts) {
    const double d = header_double(p, name, "MetaImage " + key);
    if (!std::isfinite(d)) throw input_error(name + ": MetaImage " + key + " has a non-finite number '" + p + "'");
    out.push_back(d);
  }
  return out;
}

}  // namespace

Volume read_metaimage(const std::string& path, const VolumeReadOptions& o, VolumeFileInfo& info) {
  const uint64_t size = file_size(path);
  const std::string text = read_prefix(path, size_t(std::min<uint64_t>(size, kMaxHeader)));
  size_t pos = 0;
  bool ended = false;
  uint64_t data_start = 0;
  std::optional<int64_t> ndims;
  std::string dimsize_s, type_s, spacing_s, size_s, origin_s, matrix_s, data_file, orientation;
  std::string origin_key, matrix_key;
  bool msb = false, compressed = false;
  std::optional<int64_t> header_size, compressed_size;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos) {
      throw input_error(path + ": not a MetaImage header (line " +
                        ("'" + shown(line) + "'") + " is not 'Key = Value')");
    }
    const std::string key = trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    const std::string k = lower(key);
    if (k == "ndims") ndims = header_int(value, path, "MetaImage NDims");
    else if (k == "dimsize") dimsize_s = value;
    else if (k == "elementtype") type_s = value;
    else if (k == "elementspacing") spacing_s = value;
    else if (k == "elementsize") size_s = value;
    else if (k == "offset" || k == "position" || k == "origin") origin_s = value, origin_key = key;
    else if (k == "transformmatrix" || k == "rotation" || k == "orientation") matrix_s = value, matrix_key = key;
    else if (k == "binarydatabyteordermsb" || k == "elementbyteordermsb") msb = met_bool(value, path, key);
    else if (k == "compresseddata") compressed = met_bool(value, path, key);
    else if (k == "compresseddatasize") compressed_size = header_int(value, path, "MetaImage CompressedDataSize");
    else if (k == "headersize") header_size = header_int(value, path, "MetaImage HeaderSize");
    else if (k == "anatomicalorientation") orientation = value;
    else if (k == "objecttype") {
      if (lower(value) != "image") throw input_error(path + ": MetaImage ObjectType '" + value + "' is not Image");
    } else if (k == "binarydata") {
      if (!met_bool(value, path, key)) throw input_error(path + ": MetaImage ASCII data (BinaryData = False) is not supported");
    } else if (k == "elementnumberofchannels") {
      if (header_int(value, path, "MetaImage ElementNumberOfChannels") != 1)
        throw input_error(path + ": MetaImage ElementNumberOfChannels " + value + " is not supported (scalar volumes only)");
    } else if (k == "elementdatafile") {
      data_file = value;
      ended = true;
      data_start = std::min<uint64_t>(pos, text.size());
      break;
    }
  }
  if (!ended)
    throw input_error(path + ": MetaImage header has no ElementDataFile line" +
                      (text.size() == kMaxHeader ? std::string(" in its first MiB") : std::string()));

  if (!ndims) throw input_error(path + ": MetaImage header has no NDims");
  if (*ndims != 3)
    throw input_error(path + ": MetaImage NDims " + std::to_string(*ndims) + " is not supported (3-D volumes only)");
  if (type_s.empty()) throw input_error(path + ": MetaImage header has no ElementType");
  const auto type = met_type(type_s);
  if (!type)
    throw input_error(path + ": unsupported MetaImage ElementType '" + shown(type_s) +
                      "' (supported: MET_UCHAR, MET_CHAR, MET_USHORT, MET_SHORT, MET_UINT, MET_INT, MET_FLOAT, MET_DOUBLE)");
  const auto ds = split_ws(dimsize_s);
  if (ds.size() != 3)
    throw input_error(path + ": MetaImage DimSize needs 3 numbers, got " + std::to_string(ds.size()));
  Volume v;
  for (int a = 0; a < 3; ++a) v.dims[a] = header_int(ds[a], path, "MetaImage DimSize");
  const uint64_t n = checked_sample_count(v.dims, *type, path, o.max_memory_bytes);
  const uint64_t bytes = n * sample_size(*type);
  v.sample_type = sample_type_name(*type);

  const std::string& sp = !spacing_s.empty() ? spacing_s : size_s;
  if (!sp.empty()) {
    const auto s = met_numbers(sp, 3, path, !spacing_s.empty() ? "ElementSpacing" : "ElementSize");
    for (int a = 0; a < 3; ++a) {
      if (!(s[a] > 0))
        throw input_error(path + ": MetaImage spacing " + std::to_string(s[a]) + " of axis " + std::to_string(a) +
                          " is not positive");
      v.spacing[a] = s[a];
    }
  }
  if (!origin_s.empty()) {
    const auto s = met_numbers(origin_s, 3, path, origin_key);
    v.origin = {s[0], s[1], s[2]};
  }
  if (!matrix_s.empty()) {
    const auto m = met_numbers(matrix_s, 9, path, matrix_key);
    Mat3 d{};
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) d[r][c] = m[3 * c + r];  // row c of the file's matrix = axis c
    normalize_columns(d, path, "MetaImage " + matrix_key);
    v.direction = d;
  }

  std::string data_path = path;
  uint64_t offset = data_start;
  const bool local = lower(data_file) == "local";
  if (!local) {
    if (data_file.empty()) throw input_error(path + ": MetaImage ElementDataFile is empty");
    if (lower(data_file) == "list" || data_file.find('%') != std::string::npos)
      throw input_error(path + ": MetaImage ElementDataFile '" + data_file + "' (lists and patterns) is not supported");
    data_path = sibling_path(path, data_file);
    check_data_file(path, data_path);
    offset = 0;
  }
  const uint64_t dsize = file_size(data_path);
  if (!local && header_size) {
    if (*header_size == -1) {
      if (compressed) throw input_error(path + ": MetaImage HeaderSize = -1 is not allowed with CompressedData");
      if (dsize < bytes)
        throw input_error(path + ": data is truncated: " + data_path + " has " + std::to_string(dsize) +
                          " bytes, fewer than the " + std::to_string(bytes) + " the header needs");
      offset = dsize - bytes;
    } else if (*header_size < 0) {
      throw input_error(path + ": MetaImage HeaderSize " + std::to_string(*header_size) + " is invalid");
    } else {
      offset = uint64_t(*header_size);
    }
  }
  info.format = "metaimage";
  info.endian = sample_size(*type) > 1 && msb ? "big" : "little";
  info.space = orientation;
  info.data_file = data_path;
  info.data_offset = offset;
  if (!compressed) {
    info.encoding = "raw";
    const std::string what = std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                             std::to_string(v.dims[2]) + " " + v.sample_type;
    check_data_range(path, data_path, offset, bytes, what);
    auto src = file_source(data_path, offset, bytes, data_display_name(path, data_path));
    read_samples(*src, v, *type, msb, path);
  } else {
    info.encoding = "zlib";
    if (offset > dsize) throw input_error(path + ": data is truncated (the compressed data is missing)");
    uint64_t limit = dsize - offset;
    if (compressed_size) {
      if (*compressed_size <= 0)
        throw input_error(path + ": MetaImage CompressedDataSize " + std::to_string(*compressed_size) + " is not positive");
      if (uint64_t(*compressed_size) > limit)
        throw input_error(path + ": data is truncated: CompressedDataSize " + std::to_string(*compressed_size) +
                          " is more than the " + std::to_string(limit) + " bytes left in " + data_path);
      limit = uint64_t(*compressed_size);
    }
    auto src = inflate_source(data_path, offset, ZFormat::auto_detect, limit, data_display_name(path, data_path));
    read_samples(*src, v, *type, msb, path);
  }
  return v;
}

}  // namespace ivmesh::detail
