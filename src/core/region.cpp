#include "core/region.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace ivmesh {

std::string to_string(MeshMode m) {
  switch (m) {
    case MeshMode::interior: return "interior";
    case MeshMode::exterior: return "exterior";
    case MeshMode::interval: return "interval";
    case MeshMode::surface: return "surface";
    case MeshMode::labels: return "labels";
  }
  return "?";
}

RegionSpec validate_region(RegionSpec spec, const Volume& volume) {
  if (volume.data.empty()) throw input_error("volume has no samples");
  if (spec.mode == MeshMode::labels) return spec;  // labels: checked by make_label_volume
  const auto [lo_it, hi_it] = std::minmax_element(volume.data.begin(), volume.data.end());
  const double lo = *lo_it, hi = *hi_it;
  auto range = [&] {
    std::ostringstream o;
    o << "[" << lo << ", " << hi << "]";
    return o.str();
  };
  auto check_iso = [&](double a, const char* name) {
    if (!std::isfinite(a)) throw usage_error(std::string(name) + ": isovalue must be finite");
    if (a <= lo || a > hi) {
      std::ostringstream o;
      o << "no surface: " << name << " " << a << " is outside the data range " << range()
        << " (the surface needs samples on both sides)";
      throw usage_error(o.str());
    }
  };
  if (spec.mode == MeshMode::interval) {
    if (!(spec.iso2 > spec.iso1)) {
      std::ostringstream o;
      o << "--iso2 (" << spec.iso2 << ") must be greater than --iso (" << spec.iso1 << ")";
      throw usage_error(o.str());
    }
    if (spec.below) throw usage_error("--below makes no sense in interval mode");
    // The interval [α1, α2] must hold samples and have samples outside it.
    if (spec.iso2 < lo || spec.iso1 > hi) {
      std::ostringstream o;
      o << "no surface: the interval [" << spec.iso1 << ", " << spec.iso2 << "] misses the data range " << range();
      throw usage_error(o.str());
    }
    if (spec.iso1 <= lo && spec.iso2 >= hi) {
      std::ostringstream o;
      o << "no surface: the interval [" << spec.iso1 << ", " << spec.iso2 << "] holds the whole data range " << range();
      throw usage_error(o.str());
    }
  } else {
    check_iso(spec.iso1, "--iso");
  }
  if (spec.mode == MeshMode::exterior && spec.outer == OuterKind::sphere) {
    double min_extent = 1e300;
    for (int a = 0; a < 3; ++a) min_extent = std::min(min_extent, double(volume.dims[a] - 1) * volume.spacing[a]);
    const double max_radius = 0.5 * min_extent;
    if (spec.sphere_radius == 0) {
      double min_sp = std::min({volume.spacing[0], volume.spacing[1], volume.spacing[2]});
      spec.sphere_radius = max_radius - 0.75 * min_sp;  // just inside the volume
    }
    if (!(spec.sphere_radius > 0) || spec.sphere_radius > max_radius) {
      std::ostringstream o;
      o << "--radius: " << spec.sphere_radius << " must be in (0, " << max_radius << "] for this volume";
      throw usage_error(o.str());
    }
  }
  return spec;
}

}  // namespace ivmesh
