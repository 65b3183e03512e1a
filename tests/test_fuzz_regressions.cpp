// Regression cases from the hardening work (tools/fuzz.sh, tools/soak.sh, tests/cli/resource_bounds.sh):
// each input that once crashed, hung or misbehaved, with its bytes inline, and the answer it must
// get now (an input Error naming the file, or a good read). Add one case per finding.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/gzip.hpp"
#include "io/mesh_reader.hpp"
#include "io/volume_reader.hpp"

namespace {

namespace fs = std::filesystem;

struct ScratchDir {
  fs::path dir;
  ScratchDir() {
    dir = fs::temp_directory_path() / ("ivmesh_fuzzreg_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string put(const std::string& name, const std::string& bytes) const {
    const std::string p = (dir / name).string();
    std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return p;
  }
};

// The read must end in an input Error whose message names the file.
void require_input_error_volume(const std::string& path, const ivmesh::VolumeReadOptions& o = {}) {
  try {
    (void)ivmesh::read_volume(path, o);
    FAIL("read_volume accepted " << path);
  } catch (const ivmesh::Error& e) {
    CHECK(e.kind() == ivmesh::ErrorKind::input);
    CHECK(std::string(e.what()).find(fs::path(path).filename().string()) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("fuzz regression: gzip NRRD claiming 2000^3 floats with a raised memory limit is truncated, not out of memory",
          "[fuzz]") {
  // Found by tests/cli/resource_bounds.sh: read_samples reserved the whole claimed size (32 GB)
  // before inflating, so with --max-memory above the RAM it threw bad_alloc ("out of memory",
  // exit 3) instead of reporting the short stream. Now the reservation is capped.
  ScratchDir s;
  const std::string tiny = "tiny";
  const auto z = ivmesh::deflate_bytes(tiny.data(), tiny.size(), ivmesh::ZFormat::gzip);
  const std::string path = s.put("claim.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2000 2000 2000\n"
                                                "encoding: gzip\n\n" + std::string(z.begin(), z.end()));
  ivmesh::VolumeReadOptions o;
  o.max_memory_bytes = uint64_t(64) << 30;
  require_input_error_volume(path, o);
}
