// libFuzzer target: headerless raw volumes with header bytes. The first 8 bytes are the options:
//   [0] sample type (mod 8), [1] bit 0 big endian, bits 1-2 container (0 .raw, 1 .raw.gz as is,
//   2 .raw.gz compressed here, 3 forced raw under a .dat name), [2..4] dims-1 (mod 16, so 1..16),
//   [5..6] header bytes (little endian, mod 1024), [7] spacing (1 + b/16). The rest is the file.
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  if (size < 8) return 0;
  static const char* const types[] = {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"};
  ivmesh::VolumeReadOptions o = volume_options();
  o.raw_type = types[data[0] % 8];
  o.raw_endian = (data[1] & 1) ? "big" : "little";
  const int container = (data[1] >> 1) & 3;
  for (int a = 0; a < 3; ++a) o.raw_dims[a] = 1 + data[2 + a] % 16;
  o.raw_header_bytes = (data[5] | (data[6] << 8)) % 1024;
  o.raw_spacing = {1 + data[7] / 16.0, 1, 1 + data[7] / 64.0};
  const uint8_t* rest = data + 8;
  const size_t n = size - 8;
  std::string path;
  if (container == 0) path = put("input.raw", rest, n);
  else if (container == 1) path = put("input.raw.gz", rest, n);
  else if (container == 2) {
    const auto z = ivmesh::deflate_bytes(rest, n, ivmesh::ZFormat::gzip, 1);
    path = put("input.raw.gz", z.data(), z.size());
  } else {
    o.force_raw = true;
    path = put("input.dat", rest, n);
  }
  read_volume_file(path, o);
  return 0;
}
