// libFuzzer target: MetaImage with attached data (.mha; raw or CompressedData zlib).
// The input is the whole file, written as scratch/input.mha.
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  read_volume_file(put("input.mha", data, size), volume_options());
  return 0;
}
