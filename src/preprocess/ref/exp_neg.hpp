// exp_neg(x) = e^(−x) for x ≥ 0, written out by hand so that the filter kernels' CPU twins
// (bilateral.cpp, diffusion.cpp) and their shaders compute their weights bit for bit alike:
// shaders/exp_neg.glsl is this file in GLSL, the same operations in the same order (a library exp
// differs between libm and the shader compiler). Range reduction e^(−x) = 2^(−t), t = x·log2 e,
// 2^(−t) = 2^(−n) · 2^(−f) with n = ⌊t⌋, f = t − n, and 2^(−f) = e^(−f ln 2) by its Taylor
// polynomial of degree 7 (relative error < 2e-6; < 3e-6 in all with the rounding of t); 2^(−n) is
// built from its exponent bits.
// x ≥ kExpNegCut gives 0: weights below e^(−16) ≈ 1.1e-7 do not matter to a filter, and keeping
// every nonzero weight ≥ 1.1e-7 keeps the products in the kernels away from subnormals.
//
// flush_tiny: the kernels flush values below kTiny in magnitude to 0 wherever a subnormal could
// arise (products of small numbers, cancellations), so the result does not depend on whether a
// device flushes subnormals (Mesa's llvmpipe may run with flush-to-zero, the CPU does not).
// Compiled without FMA contraction (CMakeLists.txt), as the shaders are (`precise`).
#pragma once
#include <bit>
#include <cmath>
#include <cstdint>

namespace ivmesh::ref {

inline constexpr float kExpNegCut = 16.0f;
inline constexpr float kTiny = 1e-28f;

inline float flush_tiny(float v) { return std::fabs(v) < kTiny ? 0.0f : v; }

inline float exp_neg(float x) {
  const float xc = x < kExpNegCut ? x : kExpNegCut;
  const float t = xc * 1.44269502f;  // log2 e as a float
  const int32_t n = int32_t(t);      // ⌊t⌋, t ≥ 0
  const float f = t - float(n);
  float p = -1.52527336e-05f;        // (−ln 2)^k / k!, k = 7 .. 0
  p = p * f + 0.000154035297f;
  p = p * f + -0.00133335579f;
  p = p * f + 0.00961812865f;
  p = p * f + -0.0555041097f;
  p = p * f + 0.240226507f;
  p = p * f + -0.693147182f;
  p = p * f + 1.0f;
  const float scale = std::bit_cast<float>(uint32_t(127 - n) << 23);  // 2^(−n), n ≤ 23
  const float r = p * scale;  // before the select, so that the loops that call this vectorize
  return x < kExpNegCut ? r : 0.0f;
}

}  // namespace ivmesh::ref
