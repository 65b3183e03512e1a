// libFuzzer target: NIfTI-1. Byte 0 picks the container, the rest is the file:
//   0 mod 3: scratch/input.nii as is; 1: input.nii.gz as is (a gzip stream, possibly corrupt);
//   2: input.nii.gz holding the rest gzip-compressed here (so mutations reach the header parser
//   through the bounded inflater).
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  if (size < 1) return 0;
  const int mode = data[0] % 3;
  ++data, --size;
  std::string path;
  if (mode == 0) path = put("input.nii", data, size);
  else if (mode == 1) path = put("input.nii.gz", data, size);
  else {
    const auto z = ivmesh::deflate_bytes(data, size, ivmesh::ZFormat::gzip, 1);
    path = put("input.nii.gz", z.data(), z.size());
  }
  read_volume_file(path, volume_options());
  return 0;
}
