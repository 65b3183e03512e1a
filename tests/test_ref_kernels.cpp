// The reference kernels (src/octree/ref/) against naive loops written straight from the
// definitions, and their independence of the slab (thread) count.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "octree/ref/classify.hpp"
#include "octree/ref/compact.hpp"
#include "octree/ref/decimate.hpp"
#include "octree/ref/scan.hpp"
#include "octree/ref/select_merge.hpp"

using namespace ivmesh;

namespace {

struct Classified {
  std::vector<uint8_t> code1, code2;
  std::vector<float> fmin, fmax;
};

Classified run_ref(const std::vector<float>& f, int64_t nx, int64_t ny, int64_t nz, const ref::ClassifyParams& p,
                   int slabs) {
  const size_t n = ref::cell_count(nx, ny, nz);
  Classified c{std::vector<uint8_t>(n, 0xAB), std::vector<uint8_t>(p.interval ? n : 0, 0xAB),
               std::vector<float>(n, -7.f), std::vector<float>(n, -7.f)};
  ref::classify(f, nx, ny, nz, p, c.code1, c.code2, c.fmin, c.fmax, slabs);
  return c;
}

// The definition, cell by cell and corner by corner.
Classified naive(const std::vector<float>& f, int64_t nx, int64_t ny, int64_t nz, const ref::ClassifyParams& p) {
  Classified c;
  for (int64_t k = 0; k + 1 < nz; ++k)
    for (int64_t j = 0; j + 1 < ny; ++j)
      for (int64_t i = 0; i + 1 < nx; ++i) {
        uint8_t c1 = 0, c2 = 0;
        float mn = 0, mx = 0;
        for (int b = 0; b < 8; ++b) {
          const int dx = b & 1, dy = (b >> 1) & 1, dz = (b >> 2) & 1;
          const float v = f[size_t((i + dx) + nx * ((j + dy) + ny * (k + dz)))];
          if (v >= p.alpha1) c1 |= uint8_t(1 << b);
          if (v <= p.alpha2) c2 |= uint8_t(1 << b);
          if (b == 0) mn = mx = v;
          mn = v < mn ? v : mn;
          mx = v > mx ? v : mx;
        }
        c.code1.push_back(c1);
        if (p.interval) c.code2.push_back(c2);
        c.fmin.push_back(mn);
        c.fmax.push_back(mx);
      }
  return c;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::vector<float> noise(std::mt19937& rng, size_t n) {
  // Few distinct values, so ties with the isovalues and ±0 occur often.
  const float values[] = {-1.f, -0.5f, -0.f, 0.f, 0.25f, 0.5f, 1.f, 2.f};
  std::uniform_int_distribution<int> pick(0, 7);
  std::vector<float> f(n);
  for (auto& v : f) v = values[pick(rng)];
  return f;
}

}  // namespace

TEST_CASE("ref::classify matches the definition and ignores the slab count", "[ref]") {
  const unsigned seed = std::random_device{}();
  INFO("seed " << seed);
  std::mt19937 rng(seed);
  const int64_t dims[][3] = {{2, 2, 2}, {17, 9, 33}, {5, 31, 4}, {40, 3, 7}};
  for (const auto& d : dims) {
    const auto f = noise(rng, size_t(d[0] * d[1] * d[2]));
    for (bool interval : {false, true}) {
      INFO("dims " << d[0] << "x" << d[1] << "x" << d[2] << " interval " << interval);
      const ref::ClassifyParams p{0.f, 0.5f, interval};
      const auto want = naive(f, d[0], d[1], d[2], p);
      for (int slabs : {1, 2, 3, 7}) {
        const auto got = run_ref(f, d[0], d[1], d[2], p, slabs);
        CHECK(got.code1 == want.code1);
        CHECK(got.code2 == want.code2);
        CHECK(same_bits(got.fmin, want.fmin));
        CHECK(same_bits(got.fmax, want.fmax));
      }
    }
  }
}

TEST_CASE("ref::classify: ties count as in, and min/max keep the first zero's sign", "[ref]") {
  // Corner 0 is −0, corner 1 is +0: m = v < m ? v : m keeps −0 for both min and max.
  std::vector<float> f(8, 0.f);
  f[0] = -0.f;
  const auto c = run_ref(f, 2, 2, 2, {0.f, 0.f, true}, 1);
  CHECK(c.code1[0] == 255);  // F ≥ 0 for every corner, −0 included
  CHECK(c.code2[0] == 255);  // F ≤ 0 likewise
  CHECK(std::signbit(c.fmin[0]));
  CHECK(std::signbit(c.fmax[0]));
  CHECK(ref::is_interior(c.code1[0], c.code2[0], true));
  CHECK_FALSE(ref::is_active(c.code1[0], c.code2[0], true));
  f[7] = 1.f;
  const auto d = run_ref(f, 2, 2, 2, {0.5f, 0.5f, true}, 1);
  CHECK(d.code1[0] == 128);
  CHECK(d.code2[0] == 127);
  CHECK(d.fmax[0] == 1.f);
}

TEST_CASE("ref::scan is the exclusive prefix sum mod 2^32 for any slab count", "[ref]") {
  const unsigned seed = std::random_device{}();
  INFO("seed " << seed);
  std::mt19937 rng(seed);
  for (size_t n : {size_t(0), size_t(1), size_t(2), size_t(1000), size_t(100003)}) {
    std::vector<uint32_t> in(n);
    for (auto& v : in) v = uint32_t(rng());  // full range: the sum wraps
    std::vector<uint32_t> want(n);
    uint32_t run = 0;
    for (size_t i = 0; i < n; ++i) {
      want[i] = run;
      run += in[i];
    }
    for (int slabs : {1, 2, 5}) {
      std::vector<uint32_t> out(n, 0xDEADBEEF);
      CHECK(ref::scan(in, out, slabs) == run);
      CHECK(out == want);
      std::vector<uint32_t> inplace = in;  // in and out may alias
      CHECK(ref::scan(inplace, inplace, slabs) == run);
      CHECK(inplace == want);
    }
  }
}

TEST_CASE("ref::active_flags and ref::compact list the active cells in increasing order", "[ref]") {
  const unsigned seed = std::random_device{}();
  INFO("seed " << seed);
  std::mt19937 rng(seed);
  const size_t n = 50001;
  std::vector<uint8_t> code1(n), code2(n);
  const uint8_t pool[] = {0, 255, 1, 128, 254, 7};
  for (size_t i = 0; i < n; ++i) {
    code1[i] = pool[rng() % 6];
    code2[i] = pool[rng() % 6];
  }
  for (bool interval : {false, true}) {
    std::vector<uint32_t> want;
    for (size_t i = 0; i < n; ++i) {
      const bool m1 = code1[i] != 0 && code1[i] != 255, m2 = code2[i] != 0 && code2[i] != 255;
      if (m1 || (interval && m2)) want.push_back(uint32_t(1000 + i));
    }
    for (int slabs : {1, 2, 3}) {
      CHECK(ref::active_cells(code1, code2, interval, 1000, slabs) == want);
    }
  }
}

TEST_CASE("ref kernels: 1 and 2 slabs give identical arrays on a sphere", "[ref]") {
  const int64_t n = 48;
  std::vector<float> f(size_t(n * n * n));
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i)
        f[size_t(i + n * (j + n * k))] =
            std::sqrt(float((i - 20) * (i - 20) + (j - 23) * (j - 23) + (k - 26) * (k - 26))) - 15.3f;
  const ref::ClassifyParams p{-2.f, 2.f, true};
  const auto a = run_ref(f, n, n, n, p, 1), b = run_ref(f, n, n, n, p, 2);
  CHECK(a.code1 == b.code1);
  CHECK(a.code2 == b.code2);
  CHECK(same_bits(a.fmin, b.fmin));
  CHECK(same_bits(a.fmax, b.fmax));
  const auto la = ref::active_cells(a.code1, a.code2, true, 0, 1);
  CHECK(la == ref::active_cells(b.code1, b.code2, true, 0, 2));
  CHECK(la.size() > 1000);
}

TEST_CASE("ref::decimate: view l holds the sample at min(v * 2^(l-1), n-1), the lattice error_eq5 reads", "[ref]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  const std::array<int64_t, 3> n{13, 2, 40};  // odd, minimal and even axes
  std::vector<float> volume(size_t(n[0] * n[1] * n[2]));
  for (auto& s : volume) s = u(rng);
  std::vector<float> view = volume;
  std::array<int64_t, 3> m = n;
  for (int level = 2; level <= 7; ++level) {
    std::array<int64_t, 3> o;
    view = ivmesh::ref::decimate(view, m, o);
    m = o;
    const int64_t h = int64_t(1) << (level - 1);
    for (int a = 0; a < 3; ++a) REQUIRE(m[size_t(a)] == (n[size_t(a)] - 1 + h - 1) / h + 1);
    for (int64_t k = 0; k < m[2]; ++k)
      for (int64_t j = 0; j < m[1]; ++j)
        for (int64_t i = 0; i < m[0]; ++i) {
          const int64_t x = std::min(i * h, n[0] - 1), y = std::min(j * h, n[1] - 1), z = std::min(k * h, n[2] - 1);
          REQUIRE(view[size_t(i + m[0] * (j + m[1] * k))] == volume[size_t(x + n[0] * (y + n[1] * z))]);
        }
  }
}

namespace {

// Sample states of a ball of radius r in an n³-cell volume (extended by one sample all round, as
// FieldSampler's are): st_in inside, st_out1 outside, noise flips in the shell when `noisy`.
std::vector<uint8_t> ball_states(uint32_t n, double r, bool noisy) {
  const uint32_t e = n + 3;
  std::vector<uint8_t> st(size_t(e) * e * e);
  std::mt19937 rng(11);
  for (uint32_t k = 0; k < e; ++k)
    for (uint32_t j = 0; j < e; ++j)
      for (uint32_t i = 0; i < e; ++i) {
        const double d = std::sqrt(double((i - 1.0 - n / 2.0) * (i - 1.0 - n / 2.0) + (j - 1.0 - n / 2.0) * (j - 1.0 - n / 2.0) +
                                          (k - 1.0 - n / 2.0) * (k - 1.0 - n / 2.0)));
        uint8_t s = d < r ? 0 : 1;
        if (noisy && std::abs(d - r) < 2) s = uint8_t(rng() % 5);
        st[i + e * (j + size_t(e) * k)] = s;
      }
  return st;
}

ref::SelectParams select_params(uint32_t n) {
  ref::SelectParams p;
  p.manifold.fill(0xFFFFFFFFu);  // every corner mask a disk: the corner test is exercised apart
  p.nv[0] = p.nv[1] = p.nv[2] = n;
  return p;
}

std::vector<std::vector<uint8_t>> select_all(const std::vector<uint8_t>& st, const ref::SelectParams& p, uint8_t flags,
                                             int slabs) {
  std::vector<std::vector<uint8_t>> w;
  for (int m = 0; m <= 4; ++m) {
    const uint32_t d = ref::select_cells(p.nv[0], m);
    w.emplace_back(size_t(d) * d * d, uint8_t(0xEF));
    if (m == 0) ref::select_level0(st, p, w[0], slabs);
    else ref::select_merge(w[size_t(m - 1)], std::vector<uint8_t>(w.back().size(), flags), m, false, p, w.back(), slabs);
  }
  return w;
}

}  // namespace

TEST_CASE("ref::select_merge: a cell's corner bit is its sample at the corner it shares with its parent, blocking "
          "propagates up, "
          "slab count ignored", "[ref][selection]") {
  const uint32_t n = 29;  // odd: the top cells of levels ≥ 1 lie partly outside
  const ref::SelectParams p = select_params(n);
  const std::vector<uint8_t> st = ball_states(n, 9.5, true);
  const auto w = select_all(st, p, ref::kSelSafe1 | ref::kSelErrOk, 1);
  CHECK(w == select_all(st, p, ref::kSelSafe1 | ref::kSelErrOk, 3));
  const uint32_t e = n + 3;
  size_t checked = 0, merged = 0;
  for (int m = 0; m <= 4; ++m) {
    const uint32_t d = ref::select_cells(n, m), s = 1u << m;
    for (uint32_t c = 0; c < d; ++c)
      for (uint32_t b = 0; b < d; ++b)
        for (uint32_t a = 0; a < d; ++a) {
          const uint32_t word = w[size_t(m)][a + d * (b + d * c)];
          const uint32_t own = (a & 1) | ((b & 1) << 1) | ((c & 1) << 2);
          if ((a + 1) * s > n || (b + 1) * s > n || (c + 1) * s > n) {
            CHECK(word == ref::kSelBlocked);
            continue;
          }
          uint32_t in = 0;
          for (uint32_t q = 0; q < 8; ++q) {
            const uint32_t x = (a + (q & 1)) * s + 1, y = (b + ((q >> 1) & 1)) * s + 1, z = (c + (q >> 2)) * s + 1;
            in |= uint32_t(st[x + e * (y + size_t(e) * z)] == 0) << q;
          }
          REQUIRE(((word & ref::kSelCornerIn) != 0) == (((in >> own) & 1) != 0));
          REQUIRE((word & 0x40) == 0);
          ++checked;
          if (m > 0 && !(word & ref::kSelBlocked)) {
            ++merged;
            const uint32_t cd = ref::select_cells(n, m - 1);
            for (uint32_t q = 0; q < 8; ++q)
              REQUIRE(!(w[size_t(m - 1)][2 * a + (q & 1) + cd * (2 * b + ((q >> 1) & 1) + cd * (2 * c + (q >> 2)))] &
                        ref::kSelBlocked));
          }
        }
  }
  CHECK(checked > 20000);
  CHECK(merged > 100);
}

TEST_CASE("ref::merge_rule: the selection rules one by one", "[ref][selection]") {
  ref::SelectParams p = select_params(8);
  const uint32_t in = 1u << ref::kSelIn, out1 = 1u << ref::kSelOut1, out2 = 1u << ref::kSelOut2, outer = 1u << 3;
  const uint32_t half = 0x0F;  // corners 0–3 in: a planar cut, one disk
  const uint32_t ok = ref::kSelSafe1 | ref::kSelErrOk;
  auto merge = [&](uint32_t st, uint32_t flags, bool rim = false, bool below_min = false) {
    return ref::merge_rule(st, half, flags, rim, below_min, p);
  };
  CHECK(merge(in | out1, ok) == (in | out1));                           // a boundary cell within tolerance
  CHECK(merge(in | out1, ref::kSelSafe1) & ref::kSelBlocked);           // error over the tolerance
  CHECK(merge(in | out1, ref::kSelSafe1, false, true) == (in | out1));  // ... but below --min-size
  CHECK(merge(in | out1, ref::kSelErrOk) & ref::kSelBlocked);           // topology-unsafe
  CHECK(merge(in | out1, ok, true) & ref::kSelBlocked);                 // on the outer cell layer
  CHECK(merge(in | out1 | out2, ok | ref::kSelSafe2) & ref::kSelBlocked);  // two surfaces
  CHECK(merge(in | outer, ok) & ref::kSelBlocked);                         // an outer boundary
  CHECK(merge(in | out2, ok) & ref::kSelBlocked);                          // surface 2 needs safe2
  CHECK(merge(in | out2, ref::kSelSafe2 | ref::kSelErrOk) == (in | out2));
  p.out1_surface = 2;  // st_out1 crossings are surface 2's
  CHECK(merge(in | out1, ok) & ref::kSelBlocked);
  CHECK(merge(in | out1, ref::kSelSafe2 | ref::kSelErrOk) == (in | out1));
  CHECK(merge(in, ref::kSelTooBig) == (in | ref::kSelBlocked));  // interior: only the size limit
  CHECK(merge(in, 0) == in);
  CHECK(merge(out1, ref::kSelTooBig) == out1);                                      // empty: no limit
  CHECK(merge(in | ref::kSelBlocked, ok) == ref::kSelBlocked);                      // a blocked child
  p.manifold.fill(0);
  CHECK(merge(in | out2, ref::kSelSafe2 | ref::kSelErrOk) & ref::kSelBlocked);  // corners not one disk
  CHECK(ref::level0_rule(in | out1, half, p) == (in | out1 | ref::kSelBlocked));
  CHECK(ref::level0_rule(in, 0xFF, p) == in);
  p.manifold.fill(0xFFFFFFFFu);
  CHECK(ref::level0_rule(in | out1, half, p) == (in | out1));
  CHECK(ref::level0_rule(in | out1 | out2, half, p) & ref::kSelBlocked);
}
