#include "extract/well_composed.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/field.hpp"

namespace ivmesh {
namespace {

// Candidates (a corner bit mask) of the first critical configuration of a block, 0 when none:
// the two out corners of a checkerboard face (C1), the six out corners of an antipodal in-pair
// (C2), or the two out corners of an antipodal out-pair (C2's complement).
struct CriticalTable {
  std::array<uint8_t, 256> cand{};
  CriticalTable() {
    for (unsigned m = 0; m < 256; ++m) {
      unsigned c = 0;
      for (int a = 0; a < 3 && !c; ++a)
        for (int side = 0; side < 2 && !c; ++side) {
          const int b = (a + 1) % 3, d = (a + 2) % 3;
          int q[4];
          const int ub[4] = {0, 1, 1, 0}, ud[4] = {0, 0, 1, 1};
          for (int i = 0; i < 4; ++i) q[i] = side << a | ub[i] << b | ud[i] << d;
          const bool in[4] = {((m >> q[0]) & 1u) != 0, ((m >> q[1]) & 1u) != 0, ((m >> q[2]) & 1u) != 0,
                              ((m >> q[3]) & 1u) != 0};
          if (in[0] == in[2] && in[1] == in[3] && in[0] != in[1])
            for (int i = 0; i < 4; ++i)
              if (!in[i]) c |= 1u << q[i];
        }
      for (int p = 0; p < 4 && !c; ++p) {
        const unsigned pair = 1u << p | 1u << (7 - p);
        if (m == pair) c = 0xffu & ~pair;
        else if (m == (0xffu & ~pair)) c = pair;
      }
      cand[m] = uint8_t(c);
    }
  }
};

const CriticalTable& table() {
  static const CriticalTable t;
  return t;
}

}  // namespace

bool critical_block(unsigned mask) { return table().cand[mask & 0xffu] != 0; }

PointStates make_well_composed(const FieldSampler& S, WellComposedStats* stats) {
  WellComposedStats st;
  PointStates out(S);
  const CriticalTable& T = table();
  const Volume& vol = S.volume();
  const RegionSpec& spec = S.region();
  const int64_t ns[3] = {S.ext(0), S.ext(1), S.ext(2)};
  const int64_t nc[3] = {ns[0] - 1, ns[1] - 1, ns[2] - 1};
  const size_t nsamp = size_t(ns[0] * ns[1] * ns[2]);
  auto sidx = [&](int64_t i, int64_t j, int64_t k) { return size_t(i + ns[0] * (j + ns[1] * k)); };
  // Current in-bits of the extended samples (with any earlier overrides on sample points).
  std::vector<uint8_t> in(nsamp);
  const uint8_t* states = S.sample_states();
  for (size_t s = 0; s < nsamp; ++s) in[s] = states[s] == st_in;

  // Cost of turning the out-sample (i, j, k) (extended indices) in: its physical distance to the
  // surface it lies behind; pad samples cannot be flipped.
  const Vec3 centre(0.5 * double(vol.dims[0] - 1), 0.5 * double(vol.dims[1] - 1), 0.5 * double(vol.dims[2] - 1));
  auto cost = [&](int64_t i, int64_t j, int64_t k) -> double {
    for (int a = 0; a < 3; ++a) {
      const int64_t c = a == 0 ? i : (a == 1 ? j : k);
      if (c < 1 || c > vol.dims[a]) return -1;  // pad
    }
    const LPoint p{int32_t(i * kVoxel), int32_t(j * kVoxel), int32_t(k * kVoxel)};
    const uint8_t s = S.state(p);
    if (s == st_in || s == st_void) return -1;
    const int64_t vi = i - 1, vj = j - 1, vk = k - 1;
    if (s == st_outer) {
      double d2 = 0;
      const double q[3] = {double(vi), double(vj), double(vk)};
      for (int a = 0; a < 3; ++a) {
        const double d = (q[a] - centre[a]) * vol.spacing[a];
        d2 += d * d;
      }
      return std::abs(std::sqrt(d2) - spec.sphere_radius);
    }
    const double f = vol.data[vol.index(vi, vj, vk)];
    const double alpha = s == st_out2 ? spec.iso2 : spec.iso1;
    const double g = norm(sample_gradient(vol, vi, vj, vk));
    return std::abs(f - alpha) / std::max(g, 1e-300);
  };

  std::vector<uint8_t> flipped(nsamp, 0);
  std::vector<size_t> work;  // cell indices (i + nc0·(j + nc1·k)), sorted
  work.reserve(size_t(nc[0] * nc[1] * nc[2]));
  for (size_t c = 0; c < size_t(nc[0] * nc[1] * nc[2]); ++c) work.push_back(c);
  std::vector<size_t> next;
  while (!work.empty()) {
    ++st.rounds;
    next.clear();
    for (const size_t c : work) {
      const int64_t i = int64_t(c % size_t(nc[0])), j = int64_t((c / size_t(nc[0])) % size_t(nc[1])),
                    k = int64_t(c / size_t(nc[0] * nc[1]));
      for (;;) {
        unsigned m = 0;
        for (int q = 0; q < 8; ++q) m |= unsigned(in[sidx(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1))]) << q;
        const unsigned cand = T.cand[m];
        if (!cand) break;
        ++st.critical_found;
        int best = -1;
        double best_cost = 0;
        for (int q = 0; q < 8; ++q) {
          if (!((cand >> q) & 1u)) continue;
          const double w = cost(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1));
          if (w < 0) continue;
          // Corners are visited in increasing sample index, so a tie keeps the lowest index.
          if (best < 0 || w < best_cost) best = q, best_cost = w;
        }
        if (best < 0) break;  // cannot happen (see the header): leave the block as it is
        const int64_t fi = i + (best & 1), fj = j + ((best >> 1) & 1), fk = k + ((best >> 2) & 1);
        in[sidx(fi, fj, fk)] = 1;
        flipped[sidx(fi, fj, fk)] = 1;
        ++st.flipped;
        // The 8 cells around the flipped sample are looked at again (this one right away).
        for (int q = 0; q < 8; ++q) {
          const int64_t ci = fi - 1 + (q & 1), cj = fj - 1 + ((q >> 1) & 1), ck = fk - 1 + ((q >> 2) & 1);
          if (ci < 0 || cj < 0 || ck < 0 || ci >= nc[0] || cj >= nc[1] || ck >= nc[2]) continue;
          next.push_back(size_t(ci + nc[0] * (cj + nc[1] * ck)));
        }
      }
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    work.swap(next);
  }
  // Apply in sample order (the override list is then deterministic too).
  for (int64_t k = 0; k < ns[2]; ++k)
    for (int64_t j = 0; j < ns[1]; ++j)
      for (int64_t i = 0; i < ns[0]; ++i)
        if (flipped[sidx(i, j, k)])
          out.set(LPoint{int32_t(i * kVoxel), int32_t(j * kVoxel), int32_t(k * kVoxel)}, st_in);
  if (stats) *stats = st;
  return out;
}

}  // namespace ivmesh
