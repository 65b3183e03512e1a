// libFuzzer target: detached NRRD.
// The input is "header 0xFF data" (fuzz_util.hpp split_detached):
// the header goes to scratch/input.nhdr, the data to scratch/data.raw (seeds name it in `data file:`;
// gzip-encoded seeds carry a gzip stream as the data).
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  std::string_view header, payload;
  split_detached(data, size, &header, &payload);
  put("data.raw", payload);
  read_volume_file(put("input.nhdr", header), volume_options());
  return 0;
}
