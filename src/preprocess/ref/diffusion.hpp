// diffusion: one explicit step of Perona–Malik anisotropic diffusion (1990), paper §2's second
// denoising step: u' = u + λ Σ over the 6 neighbours n of g(u_n − u) · (u_n − u), with the
// exponential conductance g(d) = e^(−(d/K)²) (exp_neg.hpp) and λ = 1/7 (stable below 1/6).
// Differences larger than about K (edges) barely diffuse, small ones (noise) smooth out. Neumann
// borders: a neighbour beyond the volume is left out (zero flux). Twin of shaders/diffusion.comp:
// the neighbours in the order −x, +x, −y, +y, −z, +z, float arithmetic, bytes identical.
#pragma once
#include <cstdint>
#include <span>

namespace ivmesh::ref {

inline constexpr float kDiffusionStep = 0.142857149f;  // 1/7 as a float

// 1 / K² as the kernels use it (float).
float diffusion_coefficient(double k);

void diffusion_step(std::span<const float> in, int64_t nx, int64_t ny, int64_t nz, float coefficient,
                    std::span<float> out, int threads);

}  // namespace ivmesh::ref
