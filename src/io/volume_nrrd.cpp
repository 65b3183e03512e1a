// NRRD reader (NRRD0001..NRRD0005): attached (.nrrd) or detached (.nhdr, or any header with a
// `data file:` field, relative to the header's folder), encodings raw and gzip/gz, `dimension: 3`,
// `sizes`, `spacings` or `space directions` (spacing = vector lengths, direction = unit vectors),
// `space origin`, `space` (recorded only), `endian` (little if absent), `byte skip` (-1: data at the
// end of a raw file; for gzip it skips decompressed bytes, as Teem does), `line skip` (raw only),
// comments and key:=value pairs. Other fields (kinds, centers, units, ...) are ignored.
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "io/volume_detail.hpp"

namespace ivmesh::detail {

namespace {

constexpr size_t kMaxHeader = 1 << 20;

std::optional<SampleType> nrrd_type(const std::string& raw) {
  // Collapse internal whitespace ("unsigned  char" -> "unsigned char").
  std::string t;
  for (const auto& w : split_ws(lower(raw))) t += (t.empty() ? "" : " ") + w;
  static const std::pair<const char*, SampleType> names[] = {
      {"signed char", SampleType::i8},        {"int8", SampleType::i8},
      {"int8_t", SampleType::i8},             {"uchar", SampleType::u8},
      {"unsigned char", SampleType::u8},      {"uint8", SampleType::u8},
      {"uint8_t", SampleType::u8},            {"short", SampleType::i16},
      {"short int", SampleType::i16},         {"signed short", SampleType::i16},
      {"signed short int", SampleType::i16},  {"int16", SampleType::i16},
      {"int16_t", SampleType::i16},           {"ushort", SampleType::u16},
      {"unsigned short", SampleType::u16},    {"unsigned short int", SampleType::u16},
      {"uint16", SampleType::u16},            {"uint16_t", SampleType::u16},
      {"int", SampleType::i32},               {"signed int", SampleType::i32},
      {"int32", SampleType::i32},             {"int32_t", SampleType::i32},
      {"uint", SampleType::u32},              {"unsigned int", SampleType::u32},
      {"uint32", SampleType::u32},            {"uint32_t", SampleType::u32},
      {"float", SampleType::f32},             {"float32", SampleType::f32},
      {"double", SampleType::f64},            {"float64", SampleType::f64}};
  for (const auto& [s, ty] : names)
    if (t == s) return ty;
  return std::nullopt;
}

// Parses "(a,b,c)" vectors (whitespace allowed inside) and "none" tokens.
std::vector<std::optional<std::array<double, 3>>> parse_vectors(const std::string& value, const std::string& name,
                                                                const std::string& field) {
  std::vector<std::optional<std::array<double, 3>>> out;
  size_t i = 0;
  while (i < value.size()) {
    if (std::isspace(static_cast<unsigned char>(value[i]))) {
      ++i;
      continue;
    }
    if (value.compare(i, 4, "none") == 0) {
      out.emplace_back(std::nullopt);
      i += 4;
      continue;
    }
    if (value[i] != '(') throw input_error(name + ": malformed vector in NRRD field '" + field + "': " + value);
    const size_t close = value.find(')', i);
    if (close == std::string::npos)
      throw input_error(name + ": unterminated vector in NRRD field '" + field + "': " + value);
    const std::string inner = value.substr(i + 1, close - i - 1);
    std::vector<std::string> parts;
    size_t start = 0;
    while (true) {
      const size_t comma = inner.find(',', start);
      parts.push_back(inner.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (parts.size() != 3)
      throw input_error(name + ": NRRD field '" + field + "' needs 3-component vectors, got (" + inner + ")");
    std::array<double, 3> v{};
    for (int c = 0; c < 3; ++c) {
      v[c] = header_double(parts[c], name, "NRRD field '" + field + "'");
      if (!std::isfinite(v[c]))
        throw input_error(name + ": non-finite number in NRRD field '" + field + "': (" + inner + ")");
    }
    out.emplace_back(v);
    i = close + 1;
  }
  return out;
}

}  // namespace

Volume read_nrrd(const std::string& path, const VolumeReadOptions& o, VolumeFileInfo& info) {
  const uint64_t size = file_size(path);
  const std::string text = read_prefix(path, size_t(std::min<uint64_t>(size, kMaxHeader)));
  if (text.size() < 8 || text.compare(0, 7, "NRRD000") != 0 || text[7] < '1' || text[7] > '5')
    throw input_error(path + ": not a NRRD file (it does not start with NRRD0001..NRRD0005)");

  // Header lines up to the first empty line (attached data follows it) or the end of a detached header.
  size_t pos = 0;
  bool ended = false;
  uint64_t data_start = 0;
  std::string type_s, encoding = "raw", endian, data_file, space;
  std::optional<int64_t> dimension;
  std::vector<std::string> sizes_s, spacings_s;
  std::string directions_s, origin_s;
  bool have_directions = false, have_origin = false;
  int64_t byte_skip = 0, line_skip = 0;
  bool first = true;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      if (text.size() == kMaxHeader)
        throw input_error(path + ": NRRD header has no end (no empty line in the first " +
                          std::to_string(kMaxHeader) + " bytes)");
      nl = text.size();
    }
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (first) {
      first = false;
      continue;  // the magic line
    }
    if (line.empty()) {
      ended = true;
      data_start = std::min<uint64_t>(pos, text.size());
      break;
    }
    if (line[0] == '#') continue;
    const size_t kv = line.find(":=");
    const size_t colon = line.find(": ");
    if (kv != std::string::npos && (colon == std::string::npos || kv < colon)) continue;  // key/value pair
    if (colon == std::string::npos) {
      bool binary = line.size() > 200;
      for (const char ch : line) binary |= (static_cast<unsigned char>(ch) < 0x20 && ch != '\t') || ch == 0x7f;
      if (binary)
        throw input_error(path + ": NRRD header is malformed (binary data before the empty line ending it?)");
      throw input_error(path + ": malformed NRRD header line '" + shown(line) + "' (expected 'field: value')");
    }
    const std::string field = lower(trim(line.substr(0, colon)));
    const std::string value = trim(line.substr(colon + 2));
    const std::string fname = "NRRD field '" + field + "'";
    if (field == "type") type_s = value;
    else if (field == "dimension") dimension = header_int(value, path, fname);
    else if (field == "sizes") sizes_s = split_ws(value);
    else if (field == "spacings") spacings_s = split_ws(value);
    else if (field == "space directions") directions_s = value, have_directions = true;
    else if (field == "space origin") origin_s = value, have_origin = true;
    else if (field == "space") space = value;
    else if (field == "space dimension") {
      if (header_int(value, path, fname) != 3)
        throw input_error(path + ": NRRD space dimension " + value + " is not supported (3 only)");
    } else if (field == "encoding") encoding = lower(value);
    else if (field == "endian") endian = lower(value);
    else if (field == "byte skip" || field == "byteskip") byte_skip = header_int(value, path, fname);
    else if (field == "line skip" || field == "lineskip") line_skip = header_int(value, path, fname);
    else if (field == "data file" || field == "datafile") data_file = value;
    // everything else (content, kinds, centers, units, thicknesses, axis mins/maxs, ...) is ignored
  }
  if (!ended && data_file.empty())
    throw input_error(path + ": NRRD header has no end (no empty line before the attached data) and no 'data file'");

  // Sample type.
  if (type_s.empty()) throw input_error(path + ": NRRD header has no 'type' field");
  const auto type = nrrd_type(type_s);
  if (!type)
    throw input_error(path + ": unsupported NRRD sample type '" + shown(type_s) +
                      "' (supported: int8/uint8/int16/uint16/int32/uint32/float/double and their aliases)");
  // Dimension and sizes.
  if (!dimension) throw input_error(path + ": NRRD header has no 'dimension' field");
  if (*dimension != 3)
    throw input_error(path + ": NRRD dimension " + std::to_string(*dimension) +
                      " is not supported (ivmesh reads 3-D scalar volumes)");
  if (sizes_s.size() != 3)
    throw input_error(path + ": NRRD field 'sizes' needs 3 numbers, got " + std::to_string(sizes_s.size()));
  Volume v;
  for (int a = 0; a < 3; ++a) v.dims[a] = header_int(sizes_s[a], path, "NRRD field 'sizes'");
  const uint64_t n = checked_sample_count(v.dims, *type, path, o.max_memory_bytes);
  const uint64_t bytes = n * sample_size(*type);
  v.sample_type = sample_type_name(*type);

  // Geometry.
  if (have_directions) {
    const auto vecs = parse_vectors(directions_s, path, "space directions");
    if (vecs.size() != 3)
      throw input_error(path + ": NRRD field 'space directions' needs 3 vectors, got " + std::to_string(vecs.size()));
    Mat3 m{};
    for (int c = 0; c < 3; ++c) {
      if (!vecs[c]) throw input_error(path + ": NRRD 'space directions' has 'none' for spatial axis " + std::to_string(c));
      for (int r = 0; r < 3; ++r) m[r][c] = (*vecs[c])[r];
    }
    v.spacing = normalize_columns(m, path, "NRRD space directions");
    v.direction = m;
  } else if (!spacings_s.empty()) {
    if (spacings_s.size() != 3)
      throw input_error(path + ": NRRD field 'spacings' needs 3 numbers, got " + std::to_string(spacings_s.size()));
    for (int a = 0; a < 3; ++a) {
      const double s = header_double(spacings_s[a], path, "NRRD field 'spacings'");
      if (std::isnan(s)) continue;  // NRRD's "unknown": keep 1
      if (!std::isfinite(s) || s == 0)
        throw input_error(path + ": NRRD spacing '" + spacings_s[a] + "' of axis " + std::to_string(a) +
                          " is not a finite non-zero number");
      v.spacing[a] = std::fabs(s);
      if (s < 0) v.direction[a][a] = -1;  // a negative spacing flips the axis
    }
  }
  if (have_origin) {
    const auto vecs = parse_vectors(origin_s, path, "space origin");
    if (vecs.size() != 1 || !vecs[0])
      throw input_error(path + ": NRRD field 'space origin' needs one vector (x,y,z): " + origin_s);
    v.origin = *vecs[0];
  }

  // Encoding and data location.
  bool gz = false;
  if (encoding == "gzip" || encoding == "gz") gz = true;
  else if (encoding != "raw")
    throw input_error(path + ": unsupported NRRD encoding '" + shown(encoding) + "' (supported: raw, gzip)");
  bool big = false;
  if (sample_size(*type) > 1) {
    if (endian == "big") big = true;
    else if (!endian.empty() && endian != "little")
      throw input_error(path + ": NRRD endian '" + shown(endian) + "' is not little or big");
  }
  std::string data_path = path;
  uint64_t offset = data_start;
  if (!data_file.empty()) {
    if (data_file == "LIST" || data_file.find('%') != std::string::npos || split_ws(data_file).size() > 1)
      throw input_error(path + ": NRRD 'data file: " + data_file + "' (lists and patterns) is not supported");
    data_path = sibling_path(path, data_file);
    check_data_file(path, data_path);
    offset = 0;
  }
  if (line_skip < 0) throw input_error(path + ": NRRD line skip " + std::to_string(line_skip) + " is negative");
  if (line_skip > 0) {
    if (gz) throw input_error(path + ": NRRD 'line skip' with gzip encoding is not supported");
    auto src = file_source(data_path, offset, file_size(data_path) - std::min(offset, file_size(data_path)));
    int64_t lines = 0;
    uint8_t c = 0;
    while (lines < line_skip) {
      if (src->read(&c, 1) != 1)
        throw input_error(path + ": data is truncated: the file ends within the " + std::to_string(line_skip) +
                          " lines of 'line skip'");
      ++offset;
      if (c == '\n') ++lines;
    }
  }
  info.format = "nrrd";
  info.encoding = gz ? "gzip" : "raw";
  info.endian = big ? "big" : "little";
  info.space = space;
  info.data_file = data_path;
  if (!gz) {
    const uint64_t dsize = file_size(data_path);
    if (byte_skip == -1) {
      if (dsize < bytes)
        throw input_error(path + ": data is truncated: 'byte skip: -1' needs " + std::to_string(bytes) +
                          " bytes but the data file has only " + std::to_string(dsize));
      offset = dsize - bytes;
    } else if (byte_skip < -1) {
      throw input_error(path + ": NRRD byte skip " + std::to_string(byte_skip) + " is invalid");
    } else {
      if (uint64_t(byte_skip) > std::numeric_limits<uint64_t>::max() - offset)
        throw input_error(path + ": NRRD byte skip is too large");
      offset += uint64_t(byte_skip);
    }
    const std::string what = std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                             std::to_string(v.dims[2]) + " " + v.sample_type;
    check_data_range(path, data_path, offset, bytes, what);
    info.data_offset = offset;
    auto src = file_source(data_path, offset, bytes, data_display_name(path, data_path));
    read_samples(*src, v, *type, big, path);
  } else {
    if (byte_skip < 0)
      throw input_error(path + ": NRRD byte skip " + std::to_string(byte_skip) + " is not allowed with gzip encoding");
    const uint64_t bound = o.max_memory_bytes ? o.max_memory_bytes : default_max_memory_bytes();
    if (uint64_t(byte_skip) > bound)
      throw input_error(path + ": NRRD byte skip " + std::to_string(byte_skip) + " is implausibly large");
    info.data_offset = offset;
    if (file_size(data_path) < offset)
      throw input_error(path + ": data is truncated (the compressed data is missing)");
    auto src = inflate_source(data_path, offset, ZFormat::auto_detect, UINT64_MAX, data_display_name(path, data_path));
    skip_bytes(*src, uint64_t(byte_skip), path, "gzip data (byte skip)");
    read_samples(*src, v, *type, big, path);
  }
  return v;
}

}  // namespace ivmesh::detail
