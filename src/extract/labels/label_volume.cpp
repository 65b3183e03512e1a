#include "extract/labels/label_volume.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "extract/labels/component_bias.hpp"
#include "extract/labels/label_smoothing.hpp"

namespace ivmesh {

namespace {

bool integer_type(const std::string& t) {
  return t.rfind("int", 0) == 0 || t.rfind("uint", 0) == 0;
}

void read_samples(const Volume& v, LabelVolume& out) {
  out.label.resize(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    const float f = v.data[i];
    if (!(f >= 0) || f > float(kMaxLabel) || f != std::floor(f)) {
      std::ostringstream m;
      m << "mesh --mode labels: sample " << i << " is " << f << "; labels must be integers 0.." << kMaxLabel;
      throw input_error(m.str());
    }
    out.label[i] = uint16_t(f);
  }
}

void count(LabelVolume& out) {
  out.voxels.assign(size_t(kMaxLabel) + 1, 0);
  for (uint16_t l : out.label) ++out.voxels[l];
}

// Labels not kept become 0: the selection, then regions under min_voxels (reported as dropped).
void select(const LabelOptions& o, LabelVolume& out) {
  std::vector<uint8_t> keep(size_t(kMaxLabel) + 1, o.keep.empty() ? 1 : 0);
  for (int64_t l : o.keep) {
    if (l <= 0 || l > kMaxLabel || out.voxels[size_t(l)] == 0)
      throw usage_error("mesh: --labels " + std::to_string(l) + " is not a label of this image (its labels: " +
                        label_list(out.present()) + ")");
    keep[size_t(l)] = 1;
  }
  keep[0] = 0;
  for (size_t l = 1; l < keep.size(); ++l)
    if (keep[l] && out.voxels[l] > 0 && out.voxels[l] < o.min_voxels) keep[l] = 0, out.dropped.push_back(uint16_t(l));
  for (uint16_t& l : out.label)
    if (!keep[l]) l = 0;
  count(out);
  if (out.present().empty()) throw usage_error("mesh --mode labels: no label left to mesh" +
                                              std::string(out.dropped.empty() ? "" : " after --min-voxels"));
}

}  // namespace

double LabelVolume::crossing(size_t u, size_t v) const {
  if (smoothed.empty()) {
    if (component.empty()) return 0.5;
    const double bu = 1 + bias(u), bv = 1 + bias(v);
    return std::clamp(bu / (bu + bv), kCrossingClamp, 1 - kCrossingClamp);
  }
  const Smoothed& s = smoothed[0];
  const uint16_t a = label[u], b = label[v];
  const double du = s.value(u, a) - s.value(u, b), dv = s.value(v, a) - s.value(v, b);
  if (!(du > 0 && dv < 0)) return 0.5;
  return std::clamp(du / (du - dv), kCrossingClamp, 1 - kCrossingClamp);
}

std::vector<uint16_t> LabelVolume::present() const {
  std::vector<uint16_t> r;
  for (size_t l = 1; l < voxels.size(); ++l)
    if (voxels[l] > 0) r.push_back(uint16_t(l));
  return r;
}

std::string label_list(const std::vector<uint16_t>& labels) {
  std::ostringstream o;
  const size_t shown = labels.size() > 40 ? 40 : labels.size();
  for (size_t i = 0; i < shown; ++i) o << (i ? ", " : "") << labels[i];
  if (shown < labels.size()) o << ", ... (" << labels.size() << " in all)";
  return o.str();
}

LabelVolume make_label_volume(const Volume& volume, const LabelOptions& options) {
  if (!integer_type(volume.sample_type))
    throw input_error("mesh --mode labels needs an integer volume (labels); this one is " + volume.sample_type +
                      " (mesh a float volume with --mode interior/interval)");
  if (options.min_voxels < 1) throw usage_error("mesh: --min-voxels must be at least 1");
  LabelVolume out;
  out.dims = volume.dims;
  read_samples(volume, out);
  count(out);
  select(options, out);
  if (options.smooth < 0 || !std::isfinite(options.smooth)) throw usage_error("mesh: --smooth-labels must be a sigma >= 0 (voxels)");
  if (options.smooth > 0) smooth_labels(out, options.smooth);
  else {
    const ComponentBiasStats st = balance_components(out);
    out.components = st.components, out.biased_components = st.biased;
  }
  return out;
}

}  // namespace ivmesh
