#include "octree/ref/classify.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace ivmesh::ref {

namespace {

// One row of cells (fixed j, k): flat loops over i that the compiler vectorizes.
void classify_row(const float* r00, const float* r10, const float* r01, const float* r11, size_t cx,
                  const ClassifyParams& p, uint8_t* c1, uint8_t* c2, float* mn, float* mx) {
  const float a1 = p.alpha1, a2 = p.alpha2;
  for (size_t i = 0; i < cx; ++i) {
    const float v0 = r00[i], v1 = r00[i + 1], v2 = r10[i], v3 = r10[i + 1];
    const float v4 = r01[i], v5 = r01[i + 1], v6 = r11[i], v7 = r11[i + 1];
    c1[i] = uint8_t((v0 >= a1 ? 1u : 0u) | (v1 >= a1 ? 2u : 0u) | (v2 >= a1 ? 4u : 0u) | (v3 >= a1 ? 8u : 0u) |
                    (v4 >= a1 ? 16u : 0u) | (v5 >= a1 ? 32u : 0u) | (v6 >= a1 ? 64u : 0u) |
                    (v7 >= a1 ? 128u : 0u));
  }
  // min/max in their own loop: mixing the byte and float stores keeps GCC from vectorizing.
  for (size_t i = 0; i < cx; ++i) {
    const float v0 = r00[i], v1 = r00[i + 1], v2 = r10[i], v3 = r10[i + 1];
    const float v4 = r01[i], v5 = r01[i + 1], v6 = r11[i], v7 = r11[i + 1];
    float m = v0, M = v0;
    m = v1 < m ? v1 : m;
    M = v1 > M ? v1 : M;
    m = v2 < m ? v2 : m;
    M = v2 > M ? v2 : M;
    m = v3 < m ? v3 : m;
    M = v3 > M ? v3 : M;
    m = v4 < m ? v4 : m;
    M = v4 > M ? v4 : M;
    m = v5 < m ? v5 : m;
    M = v5 > M ? v5 : M;
    m = v6 < m ? v6 : m;
    M = v6 > M ? v6 : M;
    m = v7 < m ? v7 : m;
    M = v7 > M ? v7 : M;
    mn[i] = m;
    mx[i] = M;
  }
  if (!p.interval) return;
  for (size_t i = 0; i < cx; ++i) {
    const float v0 = r00[i], v1 = r00[i + 1], v2 = r10[i], v3 = r10[i + 1];
    const float v4 = r01[i], v5 = r01[i + 1], v6 = r11[i], v7 = r11[i + 1];
    c2[i] = uint8_t((v0 <= a2 ? 1u : 0u) | (v1 <= a2 ? 2u : 0u) | (v2 <= a2 ? 4u : 0u) | (v3 <= a2 ? 8u : 0u) |
                    (v4 <= a2 ? 16u : 0u) | (v5 <= a2 ? 32u : 0u) | (v6 <= a2 ? 64u : 0u) |
                    (v7 <= a2 ? 128u : 0u));
  }
}

}  // namespace

void classify(std::span<const float> samples, int64_t nx, int64_t ny, int64_t nz, const ClassifyParams& params,
              std::span<uint8_t> code1, std::span<uint8_t> code2, std::span<float> fmin, std::span<float> fmax,
              int slabs) {
  const size_t cells = cell_count(nx, ny, nz);
  if (samples.size() < size_t(nx) * size_t(ny) * size_t(nz > 0 ? nz : 0) || code1.size() < cells ||
      fmin.size() < cells || fmax.size() < cells || (params.interval && code2.size() < cells))
    throw internal_error("ref::classify: array sizes do not match the volume");
  if (cells == 0) return;
  const size_t sx = size_t(nx), sy = size_t(nx) * size_t(ny);
  const size_t cx = size_t(nx - 1), cy = size_t(ny - 1), rows = cy * size_t(nz - 1);
  parallel_slabs(rows, slabs, [&](int, size_t begin, size_t end) {
    for (size_t r = begin; r < end; ++r) {
      const size_t j = r % cy, k = r / cy;
      const float* r00 = samples.data() + j * sx + k * sy;
      const size_t c = r * cx;
      classify_row(r00, r00 + sx, r00 + sy, r00 + sx + sy, cx, params, code1.data() + c,
                   params.interval ? code2.data() + c : nullptr, fmin.data() + c, fmax.data() + c);
    }
  });
}

}  // namespace ivmesh::ref
