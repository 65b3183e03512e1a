// A labelled image as the labels mesher reads it (issue 19): one integer label per sample, 0 the
// outside. Built from a Volume whose samples are integers (any integer sample type; a float volume
// is refused), with the user's label selection and minimum region size applied.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/volume.hpp"

namespace ivmesh {

struct LabelOptions {
  std::vector<int64_t> keep;  // --labels: only these are meshed (empty: every nonzero label)
  int64_t min_voxels = 1;     // --min-voxels: smaller regions count as outside
  double smooth = 0;          // --smooth-labels: Gaussian sigma, voxels (label_smoothing.hpp); 0: off
};

struct LabelVolume {
  std::array<int64_t, 3> dims{0, 0, 0};
  std::vector<uint16_t> label;          // x fastest, like Volume::data
  std::vector<int64_t> voxels;          // samples per label value (index = label), after selection
  std::vector<uint16_t> dropped;        // labels removed by min_voxels, ascending
  std::vector<uint16_t> present() const;  // labels with samples, ascending, without 0

  // With --smooth-labels: per sample the runner-up label and the smoothed indicators of the best
  // (label) and the runner-up, for interfaces placed where two indicators cross.
  struct Smoothed {
    std::vector<uint16_t> first, second;  // the two largest smoothed indicators' labels
    std::vector<float> first_value, second_value;
    std::vector<double> bias;  // per label, added to its indicator so the label keeps its volume
    double value(size_t at, uint16_t l) const {
      const double v = first[at] == l ? first_value[at] : second[at] == l ? second_value[at] : 0.0;
      return v + bias[l];
    }
  };
  std::vector<Smoothed> smoothed;  // empty, or one
  // Unsmoothed: per sample its connected component (kNoComponent for label 0), and per component
  // a bias b that moves its interfaces so that it keeps its voxel count (component_bias.hpp).
  // Both empty when every bias is 0.
  std::vector<uint32_t> component;
  std::vector<double> component_bias;
  size_t components = 0, biased_components = 0;  // for the report
  double bias(size_t at) const {
    if (component.empty() || component[at] == kNoComponent) return 0;
    return component_bias[component[at]];
  }
  // Where the interface between samples u and v (of different labels) crosses the edge from u,
  // in (0, 1): where the smoothed indicators cross, or where the biased indicators (1 + b_u)(1 − t)
  // and (1 + b_v) t meet (0.5 without biases).
  double crossing(size_t u, size_t v) const;
  // Whether some crossing may lie off the edge midpoints.
  bool moved_crossings() const { return !smoothed.empty() || !component.empty(); }
  static constexpr uint32_t kNoComponent = ~0u;

  size_t index(int64_t i, int64_t j, int64_t k) const {
    return size_t(i) + size_t(dims[0]) * (size_t(j) + size_t(dims[1]) * size_t(k));
  }
  uint16_t at(int64_t i, int64_t j, int64_t k) const { return label[index(i, j, k)]; }
  // f(x, y) for every pair of samples next to each other along an axis (y = x + that axis' stride).
  template <class F>
  void for_each_axis_edge(F f) const {
    const int64_t stride[3] = {1, dims[0], dims[0] * dims[1]};
    for (int a = 0; a < 3; ++a)
      for (int64_t k = 0; k < dims[2] - (a == 2); ++k)
        for (int64_t j = 0; j < dims[1] - (a == 1); ++j)
          for (int64_t i = 0; i < dims[0] - (a == 0); ++i) {
            const size_t x = index(i, j, k);
            f(x, x + size_t(stride[a]));
          }
  }
};

// The largest label value the mesher accepts (labels are stored as uint16; 0xFFFE/0xFFFF mark
// void and mixed octree cells).
constexpr int64_t kMaxLabel = 0xFFFD;
// Smoothed interfaces cross an edge no nearer its ends than this (keeps the cut tets from going flat).
constexpr double kCrossingClamp = 0.15;

// Throws an input Error naming the fault for a float volume, a non-integer, negative or too large
// sample, and a usage Error for a --labels value that is not in the image or impossible options.
LabelVolume make_label_volume(const Volume& volume, const LabelOptions& options);

// "3, 7 and 12" style list for messages.
std::string label_list(const std::vector<uint16_t>& labels);

}  // namespace ivmesh
