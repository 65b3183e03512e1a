// libFuzzer target: the Gmsh MSH 4.1 mesh reader behind ivmesh check.
// The input is the whole file, written as scratch/input.msh.
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  read_mesh_file(put("input.msh", data, size));
  return 0;
}
