// bilateral: the bilateral filter (Tomasi & Manduchi 1998) of a volume, paper §2's first
// denoising step. Each output sample is the weighted mean of the input samples q within radius
// 2σ_s of p (the taps), with weight w_s(q − p) · e^(−(f_q − f_p)² / (2σ_r²)): near samples of
// similar value count, samples across an edge do not, so edges stay sharp. Samples beyond the
// volume are left out. Twin of shaders/bilateral.comp: per output sample the taps in table order,
// float weights and sums from exp_neg (exp_neg.hpp), the final division in double; output bytes
// identical on both backends.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

namespace ivmesh::ref {

struct BilateralTap {
  int32_t dx, dy, dz;
  float w;  // spatial weight e^(−|d|² / (2σ_s²)), from exp_neg
};

// The offsets d with |d| ≤ 2σ_s and a nonzero weight, z then y then x ascending (the centre
// included, weight 1).
std::vector<BilateralTap> bilateral_taps(double sigma_s);
// 1 / (2σ_r²) as the kernels use it (float).
float bilateral_range_coefficient(double sigma_r);

// One output sample (x, y, z) from the taps' accumulated weight and weighted sum.
float bilateral_finish(float sw, float swf);

void bilateral(std::span<const float> in, int64_t nx, int64_t ny, int64_t nz, std::span<const BilateralTap> taps,
               float range_coefficient, std::span<float> out, int threads);

}  // namespace ivmesh::ref
