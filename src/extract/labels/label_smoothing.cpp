#include "extract/labels/label_smoothing.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace ivmesh {

namespace {

using Box = std::array<int64_t, 6>;  // lo x y z, hi x y z (inclusive)

std::vector<float> gaussian_taps(double sigma) {
  const int r = int(std::ceil(3 * sigma));
  std::vector<float> w(size_t(2 * r + 1));
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += w[size_t(i + r)] = float(std::exp(-0.5 * i * i / (sigma * sigma)));
  for (float& x : w) x = float(x / sum);
  return w;
}

// In place along one axis of a box-shaped buffer (dims n), clamped at the buffer's ends.
void convolve_axis(std::vector<float>& f, const std::array<int64_t, 3>& n, int axis, const std::vector<float>& w) {
  const int64_t r = int64_t(w.size() / 2), len = n[size_t(axis)];
  const int64_t stride = axis == 0 ? 1 : axis == 1 ? n[0] : n[0] * n[1];
  std::vector<float> line(static_cast<size_t>(len)), out(static_cast<size_t>(len));
  const int64_t lines = n[0] * n[1] * n[2] / len;
  for (int64_t li = 0; li < lines; ++li) {
    // The line's first sample: li enumerates the other two axes in order.
    int64_t base;
    if (axis == 0) base = li * n[0];
    else if (axis == 1) base = (li / n[0]) * n[0] * n[1] + li % n[0];
    else base = li;
    for (int64_t i = 0; i < len; ++i) line[size_t(i)] = f[size_t(base + i * stride)];
    for (int64_t i = 0; i < len; ++i) {
      float s = 0;
      for (int64_t k = -r; k <= r; ++k) s += w[size_t(k + r)] * line[size_t(std::clamp<int64_t>(i + k, 0, len - 1))];
      out[size_t(i)] = s;
    }
    for (int64_t i = 0; i < len; ++i) f[size_t(base + i * stride)] = out[size_t(i)];
  }
}

std::vector<Box> bounding_boxes(const LabelVolume& v) {
  std::vector<Box> b(v.voxels.size(), Box{v.dims[0], v.dims[1], v.dims[2], -1, -1, -1});
  for (int64_t k = 0; k < v.dims[2]; ++k)
    for (int64_t j = 0; j < v.dims[1]; ++j)
      for (int64_t i = 0; i < v.dims[0]; ++i) {
        Box& x = b[v.at(i, j, k)];
        x = {std::min(x[0], i), std::min(x[1], j), std::min(x[2], k), std::max(x[3], i), std::max(x[4], j), std::max(x[5], k)};
      }
  return b;
}

// Per-label biases so that each label keeps its volume (its original sample count): a few damped
// rounds of Δb = (target − volume) · |∇G| / area, |∇G| ≈ 1/(σ√(2π)) across a smoothed step and the
// area estimated from the original boundary samples.
void balance_volumes(LabelVolume::Smoothed& s, const std::vector<int64_t>& target, const std::vector<uint16_t>& original,
                     const LabelVolume& v, double sigma, std::vector<uint16_t>& label) {
  const size_t n = label.size();
  s.bias.assign(target.size(), 0.0);
  const double slope = 1 / (sigma * std::sqrt(2 * 3.141592653589793));
  std::vector<int64_t> boundary(target.size(), 0);
  for (int64_t k = 0; k < v.dims[2]; ++k)
    for (int64_t j = 0; j < v.dims[1]; ++j)
      for (int64_t i = 0; i + 1 < v.dims[0]; ++i) {
        const size_t x = v.index(i, j, k);
        if (original[x] != original[x + 1]) ++boundary[original[x]], ++boundary[original[x + 1]];
      }
  // The volume a label will have: its samples, plus on every axis edge to another label the
  // interface's offset from the midpoint (its voxel face moves with it).
  const auto assign = [&](std::vector<double>& count) {
    count.assign(target.size(), 0);
    for (size_t x = 0; x < n; ++x) {
      const bool second = s.second[x] != 0xFFFF && s.value(x, s.second[x]) > s.value(x, s.first[x]);
      label[x] = second ? s.second[x] : s.first[x];
      count[label[x]] += 1;
    }
    v.for_each_axis_edge([&](size_t x, size_t y) {
      const uint16_t la = label[x], lb = label[y];
      if (la == lb) return;
      const double du = s.value(x, la) - s.value(x, lb), dv = s.value(y, la) - s.value(y, lb);
      if (!(du > 0 && dv < 0)) return;
      const double t = std::clamp(du / (du - dv), kCrossingClamp, 1 - kCrossingClamp) - 0.5;
      count[la] += t, count[lb] -= t;
    });
  };
  std::vector<double> count;
  for (int round = 0; round < 12; ++round) {
    assign(count);
    for (size_t l = 0; l < target.size(); ++l)
      if (target[l] > 0 && boundary[l] > 0)
        s.bias[l] += 0.7 * (double(target[l]) - count[l]) * slope / (0.5 * double(boundary[l]) * 3);
  }
  assign(count);
}

}  // namespace

void smooth_labels(LabelVolume& v, double sigma) {
  const std::vector<float> w = gaussian_taps(sigma);
  const int64_t margin = int64_t(w.size() / 2);
  const std::vector<Box> boxes = bounding_boxes(v);
  const std::vector<uint16_t> original = v.label;
  const size_t n = v.label.size();
  LabelVolume::Smoothed s{std::vector<uint16_t>(n, 0), std::vector<uint16_t>(n, 0xFFFF), std::vector<float>(n, -1.f),
                          std::vector<float>(n, -1.f), {}};
  for (size_t l = 0; l < boxes.size(); ++l) {
    if (v.voxels[l] == 0) continue;
    Box b = boxes[l];
    for (int a = 0; a < 3; ++a) b[size_t(a)] = std::max<int64_t>(0, b[size_t(a)] - margin), b[size_t(a + 3)] = std::min(v.dims[size_t(a)] - 1, b[size_t(a + 3)] + margin);
    const std::array<int64_t, 3> bn{b[3] - b[0] + 1, b[4] - b[1] + 1, b[5] - b[2] + 1};
    std::vector<float> f(size_t(bn[0] * bn[1] * bn[2]));
    const auto at = [&](int64_t i, int64_t j, int64_t k) { return size_t(i + bn[0] * (j + bn[1] * k)); };
    for (int64_t k = 0; k < bn[2]; ++k)
      for (int64_t j = 0; j < bn[1]; ++j)
        for (int64_t i = 0; i < bn[0]; ++i) f[at(i, j, k)] = original[v.index(b[0] + i, b[1] + j, b[2] + k)] == l ? 1.f : 0.f;
    for (int a = 0; a < 3; ++a) convolve_axis(f, bn, a, w);
    for (int64_t k = 0; k < bn[2]; ++k)
      for (int64_t j = 0; j < bn[1]; ++j)
        for (int64_t i = 0; i < bn[0]; ++i) {
          const float g = f[at(i, j, k)];
          const size_t x = v.index(b[0] + i, b[1] + j, b[2] + k);
          if (g > s.first_value[x]) {
            s.second[x] = s.first[x], s.second_value[x] = s.first_value[x];
            s.first[x] = uint16_t(l), s.first_value[x] = g;
          } else if (g > s.second_value[x]) {
            s.second[x] = uint16_t(l), s.second_value[x] = g;
          }
        }
  }
  std::vector<uint16_t> best(n, 0);
  balance_volumes(s, v.voxels, original, v, sigma, best);
  std::vector<int64_t> after(v.voxels.size(), 0);
  for (uint16_t l : best) ++after[l];
  for (size_t i = 0; i < n; ++i)  // no region vanishes: a label with no sample left keeps its own
    if (original[i] != 0 && after[original[i]] == 0) best[i] = original[i];
  v.label = std::move(best);
  v.voxels.assign(v.voxels.size(), 0);
  for (uint16_t l : v.label) ++v.voxels[l];
  v.smoothed.push_back(std::move(s));
}

}  // namespace ivmesh
