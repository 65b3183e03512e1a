// ivmesh_soak_volume SEED OUT.nrrd: one random case of the soak test (tools/soak.sh).
// Writes a smoothed-noise volume (synth/noise.hpp) of random size (each axis 9..65), smoothing,
// anisotropic spacing, origin and (sometimes mirrored) direction as NRRD (raw or gzip), and prints
// the meshing parameters chosen for it as shell assignments, one line:
//   DIMS=X,Y,Z SPACING=a,b,c SMOOTH=s MODE=m ISO=A ISO2=B BELOW=0|1 ELEMENT=e OUTER=sphere|box EXPECT=ok|refuse
// MODE is interior|interval|surface|exterior; ISO2 is empty unless MODE=interval. Isovalues are
// mostly inside the data range (some exactly on a sample value, so ties occur), sometimes outside
// it or with ISO2 <= ISO: EXPECT=refuse marks the cases the mesher should refuse (exit 2), as a hint
// for the report only (soak.sh accepts a refusal in any case). Deterministic in SEED.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "io/volume_writer.hpp"
#include "synth/noise.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: ivmesh_soak_volume SEED OUT.nrrd\n");
    return 2;
  }
  try {
    const uint64_t seed = std::strtoull(argv[1], nullptr, 10);
    ivmesh::Rng rng(ivmesh::mix64(seed ^ 0x50a4u));
    std::array<int64_t, 3> dims;
    // Mostly small volumes (the soak wants many cases), a tail up to 65 per axis.
    const int64_t top = rng.uniform() < 0.7 ? 9 + int64_t(rng.below(24)) : 9 + int64_t(rng.below(57));
    for (auto& d : dims) d = std::max<int64_t>(9, top - int64_t(rng.below(uint64_t(top - 8))) / 2);
    const double smooth = rng.uniform(0.4, 4.0);
    ivmesh::Volume v = ivmesh::make_smoothed_noise(seed, dims, smooth);
    for (auto& s : v.spacing) s = rng.uniform() < 0.3 ? 1.0 : rng.uniform(0.25, 3.0);
    for (auto& o : v.origin) o = rng.uniform(-50, 50);
    if (rng.uniform() < 0.2) v.direction[0][0] = -1;  // mirrored frame: orientation must survive
    if (rng.uniform() < 0.1) {                        // axes permuted
      v.direction = ivmesh::Mat3{};
      v.direction[0][1] = v.direction[1][2] = v.direction[2][0] = 1;
    }
    ivmesh::write_nrrd(argv[2], v, rng.uniform() < 0.5);

    float lo = v.data[0], hi = v.data[0];
    for (float f : v.data) lo = std::min(lo, f), hi = std::max(hi, f);
    auto inside_value = [&] {
      if (rng.uniform() < 0.15) return double(v.data[rng.below(v.data.size())]);  // a tie with a sample
      return lo + (hi - lo) * rng.uniform(0.02, 0.98);
    };
    bool refuse = false;
    double iso = inside_value(), iso2 = 0;
    if (rng.uniform() < 0.08) {  // outside the data range
      iso = rng.uniform() < 0.5 ? lo - rng.uniform(0.01, 1) : hi + rng.uniform(0.01, 1);
      refuse = true;
    }
    const double u = rng.uniform();
    const std::string mode = u < 0.4 ? "interior" : u < 0.7 ? "interval" : u < 0.9 ? "surface" : "exterior";
    if (mode == "interval") {
      double a = inside_value(), b = inside_value();
      if (a > b) std::swap(a, b);
      if (!refuse) iso = a;
      iso2 = b;
      if (rng.uniform() < 0.05) iso2 = iso, refuse = true;  // empty interval
    }
    std::string element;
    const double e = rng.uniform();
    if (mode == "surface") element = e < 0.5 ? "tri" : "quad";
    else element = e < 0.55 ? "tet" : e < 0.9 ? "hex" : e < 0.95 ? "tri" : "quad";
    const bool below = mode != "interval" && rng.uniform() < 0.25;
    const char* outer = rng.uniform() < 0.5 ? "sphere" : "box";
    char iso2_text[64] = "";
    if (mode == "interval") std::snprintf(iso2_text, sizeof iso2_text, "%.9g", iso2);
    std::printf("DIMS=%lld,%lld,%lld SPACING=%.6g,%.6g,%.6g SMOOTH=%.4g MODE=%s ISO=%.9g ISO2=%s BELOW=%d ELEMENT=%s "
                "OUTER=%s EXPECT=%s\n",
                (long long)dims[0], (long long)dims[1], (long long)dims[2], v.spacing[0], v.spacing[1], v.spacing[2],
                smooth, mode.c_str(), iso, iso2_text, below ? 1 : 0,
                element.c_str(), outer, refuse ? "refuse" : "ok");
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "ivmesh_soak_volume: %s\n", ex.what());
    return 1;
  }
  return 0;
}
