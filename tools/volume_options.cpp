#include "volume_options.hpp"

#include <cctype>
#include <cmath>

#include "core/error.hpp"

namespace ivmesh::cli {

std::vector<OptionSpec> volume_option_specs() {
  return {
      {"raw", false, "read the file as headerless raw samples (needs --dims and --type)"},
      {"dims", true, "raw: X,Y,Z sample counts"},
      {"type", true, "raw: uint8|int8|uint16|int16|uint32|int32|float32|float64"},
      {"endian", true, "raw: little|big (default little)"},
      {"spacing", true, "raw: a,b,c sample spacing (default 1,1,1)"},
      {"header-bytes", true, "raw: bytes to skip before the samples (default 0)"},
      {"nan-as", true, "replace NaN/Inf samples with this value (default: refuse them)"},
      {"max-memory", true, "largest volume to load, in bytes (suffix K/M/G/T; default half the RAM)"},
  };
}

uint64_t parse_byte_size(const std::string& text, const std::string& what) {
  std::string t = text;
  uint64_t mult = 1;
  if (!t.empty()) {
    const char c = char(std::toupper(static_cast<unsigned char>(t.back())));
    const int shift = c == 'K' ? 10 : c == 'M' ? 20 : c == 'G' ? 30 : c == 'T' ? 40 : 0;
    if (shift) {
      mult = uint64_t(1) << shift;
      t.pop_back();
      if (!t.empty() && (t.back() == 'i' || t.back() == 'I')) t.pop_back();  // "MiB"-like "Mi"
    } else if (c == 'B' && t.size() > 1) {
      t.pop_back();
      return parse_byte_size(t, what);
    }
  }
  const double v = parse_double(t, what);
  if (!(v > 0) || v * double(mult) > 1.8e19)
    throw usage_error(what + ": expected a positive byte count (suffix K/M/G/T allowed), got '" + text + "'");
  return uint64_t(std::llround(v * double(mult)));
}

VolumeReadOptions volume_options_from(const Args& args) {
  VolumeReadOptions o;
  o.force_raw = args.has("raw");
  if (args.has("dims")) {
    const auto d = parse_number_list(args.get("dims"), "--dims", 3);
    for (int a = 0; a < 3; ++a) {
      if (d[a] < 1 || d[a] > 1e12 || d[a] != std::floor(d[a]))
        throw usage_error("--dims: expected three positive whole numbers, got '" + args.get("dims") + "'");
      o.raw_dims[a] = int64_t(d[a]);
    }
  }
  if (args.has("type"))
    o.raw_type = args.get_choice("type", "", {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"});
  o.raw_endian = args.get_choice("endian", "little", {"little", "big"});
  if (args.has("spacing")) {
    const auto s = parse_number_list(args.get("spacing"), "--spacing", 3);
    for (int a = 0; a < 3; ++a) {
      if (!(s[a] > 0)) throw usage_error("--spacing: expected three positive numbers, got '" + args.get("spacing") + "'");
      o.raw_spacing[a] = s[a];
    }
  }
  o.raw_header_bytes = uint64_t(args.get_int("header-bytes", 0, 0, INT64_MAX));
  if (args.has("nan-as")) o.nan_as = float(args.get_double("nan-as", 0, -3.4e38, 3.4e38));
  if (args.has("max-memory")) o.max_memory_bytes = parse_byte_size(args.get("max-memory"), "--max-memory");
  if (o.force_raw && (o.raw_dims[0] == 0 || o.raw_type.empty()))
    throw usage_error("--raw needs --dims X,Y,Z and --type T");
  return o;
}

}  // namespace ivmesh::cli
