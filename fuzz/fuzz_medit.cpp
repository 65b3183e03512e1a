// libFuzzer target: the MEDIT .mesh reader behind ivmesh check.
// The input is the whole file, written as scratch/input.mesh.
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  read_mesh_file(put("input.mesh", data, size));
  return 0;
}
