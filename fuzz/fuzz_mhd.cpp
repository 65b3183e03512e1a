// libFuzzer target: detached MetaImage (.mhd with ElementDataFile).
// The input is "header 0xFF data" (fuzz_util.hpp split_detached):
// the header goes to scratch/input.mhd, the data to scratch/data.raw (seeds name it in ElementDataFile;
// CompressedData seeds carry a zlib stream as the data).
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ivmesh_fuzz;
  std::string_view header, payload;
  split_detached(data, size, &header, &payload);
  put("data.raw", payload);
  read_volume_file(put("input.mhd", header), volume_options());
  return 0;
}
