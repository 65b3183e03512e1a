#include "pictures/slice_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include "core/error.hpp"
#include "core/format.hpp"

namespace ivmesh {

namespace {

const char kAxisNames[] = "xyz";

std::string num(double v) { return format_number(v, "%.6g"); }

// Without a volume: the mesh's coordinate range along each axis.
std::array<std::array<double, 2>, 3> mesh_bounds(const Mesh& m) {
  std::array<std::array<double, 2>, 3> r{};
  const std::vector<double>* c[3] = {&m.x, &m.y, &m.z};
  for (int a = 0; a < 3; ++a) {
    const auto [lo, hi] = std::minmax_element(c[a]->begin(), c[a]->end());
    r[size_t(a)] = {*lo, *hi};
  }
  return r;
}

void set_view_of_mesh(SliceScene& s, const Mesh& mesh, int axis) {
  const auto b = mesh_bounds(mesh);
  const auto uv = in_plane_axes(axis);
  const auto &bu = b[size_t(uv[0])], &bv = b[size_t(uv[1])];
  const double margin = 0.03 * std::max({bu[1] - bu[0], bv[1] - bv[0], 1e-9});
  s.u_lo = bu[0] - margin, s.u_hi = bu[1] + margin, s.v_lo = bv[0] - margin, s.v_hi = bv[1] + margin;
}

}  // namespace

double centre_plane(const Mesh& mesh, const Volume* volume, int axis) {
  if (volume) return double(volume->dims[size_t(axis)] / 2);
  if (mesh.num_vertices() == 0) return 0;
  const auto b = mesh_bounds(mesh)[size_t(axis)];
  return (b[0] + b[1]) / 2;
}

int axis_from_name(const std::string& name) {
  return name == "x" ? 0 : name == "y" ? 1 : name == "z" ? 2 : -1;
}

double slice_plane(const Mesh& mesh, const Volume* volume, int axis, double at) {
  if (axis < 0 || axis > 2) throw usage_error("slice: the axis must be x, y or z");
  if (volume) {
    const int64_t n = volume->dims[size_t(axis)];
    const double k = std::round(at);
    if (!(k >= 0 && k < double(n)))
      throw usage_error(std::string("slice: --at ") + num(at) + " is outside the volume's " + kAxisNames[axis] +
                        " planes 0.." + std::to_string(n - 1));
    return k;
  }
  if (mesh.num_vertices() == 0) throw usage_error("slice: the mesh has no vertices");
  const auto b = mesh_bounds(mesh)[size_t(axis)];
  if (!(at > b[0] && at <= b[1]))
    throw usage_error(std::string("slice: --at ") + num(at) + " misses the mesh, whose " + kAxisNames[axis] +
                      " range is " + num(b[0]) + ".." + num(b[1]));
  return at;
}

SliceScene make_slice_scene(const Mesh& mesh, const Volume* volume, int axis, double at, SliceColour colour) {
  const double plane = slice_plane(mesh, volume, axis, at);
  SliceScene s;
  s.colour = colour;
  if (volume) {
    s.grey = grey_slice(*volume, axis, int64_t(plane), robust_range(*volume));
    s.u_lo = -0.5, s.u_hi = double(s.grey.nu) - 0.5, s.v_lo = -0.5, s.v_hi = double(s.grey.nv) - 0.5;
    const auto uv = in_plane_axes(axis);
    const double su = volume->spacing[size_t(uv[0])], sv = volume->spacing[size_t(uv[1])];
    s.aspect_u = su / std::min(su, sv);
    s.aspect_v = sv / std::min(su, sv);
  } else {
    set_view_of_mesh(s, mesh, axis);
  }
  s.cut = cut_mesh(mesh, volume ? *volume : Volume{}, axis, plane);
  std::set<int32_t> regions;
  for (const CutPolygon& p : s.cut.polygons) regions.insert(p.region);
  s.regions.assign(regions.begin(), regions.end());
  s.has_tets = s.cut.tets_cut > 0;
  s.has_hexes = s.cut.hexes_cut > 0;
  return s;
}

SliceLayout slice_layout(const SliceScene& s) {
  SliceLayout l;
  const double du = (s.u_hi - s.u_lo) * s.aspect_u, dv = (s.v_hi - s.v_lo) * s.aspect_v, longest = std::max(du, dv);
  const double k = s.grey.value.empty() ? 800.0 / longest : std::max(1.0, std::ceil(800.0 / longest));
  l.scale_u = k * s.aspect_u;
  l.scale_v = k * s.aspect_v;
  l.view_w = int(std::ceil(du * k - 1e-9));
  l.view_h = int(std::ceil(dv * k - 1e-9));
  l.width = l.view_w + l.legend_w;
  l.height = std::max(l.view_h, 300);
  l.u_lo = s.u_lo;
  l.v_hi = s.v_hi;
  return l;
}

Rgb polygon_colour(const SliceScene& s, const CutPolygon& p) {
  return s.colour == SliceColour::region ? region_colour(p.region) : ramp_colour(quality_position(p.quality, p.hex));
}

double fill_alpha(const SliceScene& s) {
  if (s.grey.value.empty()) return 1.0;
  return s.colour == SliceColour::region ? 0.55 : 0.85;
}

bool draw_element_edges(const SliceScene& s, const SliceLayout& l) {
  if (s.cut.polygons.empty()) return false;
  double area = 0;
  for (const CutPolygon& p : s.cut.polygons)
    for (uint32_t i = 0; i < p.count; ++i) {
      const uint32_t a = p.first + i, b = p.first + (i + 1) % p.count;
      area += s.cut.u[a] * s.cut.v[b] - s.cut.u[b] * s.cut.v[a];
    }
  return std::fabs(area) / 2 * l.scale_u * l.scale_v / double(s.cut.polygons.size()) >= 16;
}

bool is_slice_picture_extension(const std::string& path) {
  auto ends = [&](const char* e) {
    const size_t n = std::strlen(e);
    return path.size() > n && path.compare(path.size() - n, n, e) == 0;
  };
  return ends(".png") || ends(".svg");
}

}  // namespace ivmesh
