// libFuzzer target: the VTU mesh reader behind ivmesh check (ascii/base64/appended, zlib).
// The input is the whole file, written as scratch/input.vtu.
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  read_mesh_file(put("input.vtu", data, size));
  return 0;
}
