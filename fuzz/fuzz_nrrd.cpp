// libFuzzer target: NRRD with attached data (raw or gzip encoding, as the header says).
// The input is the whole file, written as scratch/input.nrrd.
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  read_volume_file(put("input.nrrd", data, size), volume_options());
  return 0;
}
