#include "pictures/plane_cut.hpp"

#include <algorithm>
#include <cmath>

#include "core/parallel.hpp"
#include "quality/metrics.hpp"

namespace ivmesh {

std::array<int, 2> in_plane_axes(int axis) {
  if (axis == 0) return {1, 2};
  if (axis == 1) return {0, 2};
  return {0, 1};
}

namespace {

constexpr int kTetEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
constexpr int kQuadEdges[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
constexpr int kTriEdges[3][2] = {{0, 1}, {1, 2}, {2, 0}};

// Vertex positions in voxel index space, one array per axis.
struct IndexCoords {
  std::vector<double> c[3];
};

IndexCoords index_coords(const Mesh& m, const Volume& grid) {
  const Mat3 inv = grid.index_matrix();
  IndexCoords ic;
  for (auto& a : ic.c) a.resize(m.num_vertices());
  parallel_slabs(m.num_vertices(), thread_count(), [&](int, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const auto p = grid.to_index(inv, m.x[i], m.y[i], m.z[i]);
      for (int a = 0; a < 3; ++a) ic.c[a][i] = p[size_t(a)];
    }
  });
  return ic;
}

struct Cutter {
  const IndexCoords& ic;
  int axis;
  double at;
  std::array<int, 2> uv;

  // The points where the element's edges cross the plane (a vertex on it counts as above).
  template <size_t N>
  int crossings(const uint32_t* vert, const int (*edges)[2], size_t nedges, std::array<double, 2 * N>& out) const {
    int k = 0;
    for (size_t e = 0; e < nedges; ++e) {
      const uint32_t a = vert[edges[e][0]], b = vert[edges[e][1]];
      const double da = ic.c[axis][a] - at, db = ic.c[axis][b] - at;
      if ((da >= 0) == (db >= 0)) continue;
      const double t = da / (da - db);
      out[size_t(2 * k)] = ic.c[uv[0]][a] + t * (ic.c[uv[0]][b] - ic.c[uv[0]][a]);
      out[size_t(2 * k + 1)] = ic.c[uv[1]][a] + t * (ic.c[uv[1]][b] - ic.c[uv[1]][a]);
      ++k;
    }
    return k;
  }
  bool spans(const uint32_t* vert, int n) const {
    double lo = ic.c[axis][vert[0]], hi = lo;
    for (int i = 1; i < n; ++i) lo = std::min(lo, ic.c[axis][vert[i]]), hi = std::max(hi, ic.c[axis][vert[i]]);
    return lo < at && hi >= at;
  }
};

// Orders the crossing points of a convex cut around their centroid and appends them when the
// polygon has area (a cut through a vertex or an edge only has none).
bool append_polygon(const double* pts, int k, PlaneCut& out, CutPolygon poly) {
  if (k < 3) return false;
  double cu = 0, cv = 0;
  for (int i = 0; i < k; ++i) cu += pts[2 * i], cv += pts[2 * i + 1];
  cu /= k, cv /= k;
  int order[12];
  double angle[12];
  for (int i = 0; i < k; ++i) order[i] = i, angle[i] = std::atan2(pts[2 * i + 1] - cv, pts[2 * i] - cu);
  std::sort(order, order + k, [&](int a, int b) { return angle[a] < angle[b]; });
  double area2 = 0;
  for (int i = 0; i < k; ++i) {
    const double* p = pts + 2 * order[i];
    const double* q = pts + 2 * order[(i + 1) % k];
    area2 += p[0] * q[1] - q[0] * p[1];
  }
  if (!(std::fabs(area2) > 1e-12)) return false;
  poly.first = uint32_t(out.u.size());
  poly.count = uint32_t(k);
  for (int i = 0; i < k; ++i) out.u.push_back(pts[2 * order[i]]), out.v.push_back(pts[2 * order[i] + 1]);
  out.polygons.push_back(poly);
  return true;
}

Vec3 position(const Mesh& m, uint32_t v) { return {m.x[v], m.y[v], m.z[v]}; }

// Elements [b, e) of one type (N corners, edge list of NE edges); `quality` gives an element's
// figure from its corners' positions.
template <int N, size_t NE, typename Quality>
size_t cut_cells(const std::vector<uint32_t>& conn, const std::vector<int32_t>& region, const int (*edges)[2],
                 const Mesh& m, const Cutter& c, size_t b, size_t e, bool hex, Quality quality, PlaneCut& out) {
  std::array<double, 2 * NE> pts{};
  size_t cut = 0;
  for (size_t t = b; t < e; ++t) {
    const uint32_t* v = &conn[size_t(N) * t];
    if (!c.spans(v, N)) continue;
    const int k = c.crossings<NE>(v, edges, NE, pts);
    std::array<Vec3, N> p;
    for (int i = 0; i < N; ++i) p[size_t(i)] = position(m, v[i]);
    CutPolygon poly;
    poly.region = t < region.size() ? region[t] : 0;
    poly.quality = quality(p);
    poly.hex = hex;
    cut += append_polygon(pts.data(), k, out, poly);
  }
  return cut;
}

void cut_tets(const Mesh& m, const Cutter& c, size_t b, size_t e, PlaneCut& out) {
  auto min_dihedral = [](const std::array<Vec3, 4>& p) { return tet_dihedral_range(p[0], p[1], p[2], p[3])[0]; };
  out.tets_cut += cut_cells<4, 6>(m.tets, m.tet_region, kTetEdges, m, c, b, e, false, min_dihedral, out);
}

void cut_hexes(const Mesh& m, const Cutter& c, size_t b, size_t e, PlaneCut& out) {
  auto jacobian = [](const std::array<Vec3, 8>& p) { return hex_scaled_jacobian(p); };
  out.hexes_cut += cut_cells<8, 12>(m.hexes, m.hex_region, kHexEdges, m, c, b, e, true, jacobian, out);
}

// Boundary faces (triangles, then quads) crossing the plane: one segment each.
void cut_faces(const std::vector<uint32_t>& faces, int per, const Cutter& c, PlaneCut& out) {
  std::array<double, 8> pts{};
  for (size_t f = 0; f + size_t(per) <= faces.size(); f += size_t(per)) {
    if (!c.spans(&faces[f], per)) continue;
    if (c.crossings<4>(&faces[f], per == 3 ? kTriEdges : kQuadEdges, size_t(per), pts) == 2)
      out.outline.push_back({pts[0], pts[1], pts[2], pts[3]});
  }
}

void append(PlaneCut& to, const PlaneCut& from) {
  const uint32_t base = uint32_t(to.u.size());
  to.u.insert(to.u.end(), from.u.begin(), from.u.end());
  to.v.insert(to.v.end(), from.v.begin(), from.v.end());
  for (CutPolygon p : from.polygons) p.first += base, to.polygons.push_back(p);
  to.tets_cut += from.tets_cut;
  to.hexes_cut += from.hexes_cut;
}

}  // namespace

PlaneCut cut_mesh(const Mesh& mesh, const Volume& grid, int axis, double at) {
  const IndexCoords ic = index_coords(mesh, grid);
  const Cutter c{ic, axis, at, in_plane_axes(axis)};
  PlaneCut cut;
  cut.axis = axis;
  cut.at = at;
  const int slabs = thread_count();
  std::vector<PlaneCut> parts(size_t(2 * slabs));
  parallel_slabs(mesh.num_tets(), slabs, [&](int s, size_t b, size_t e) { cut_tets(mesh, c, b, e, parts[size_t(s)]); });
  parallel_slabs(mesh.num_hexes(), slabs,
                 [&](int s, size_t b, size_t e) { cut_hexes(mesh, c, b, e, parts[size_t(slabs + s)]); });
  for (const PlaneCut& p : parts) append(cut, p);
  cut_faces(mesh.tris, 3, c, cut);
  cut_faces(mesh.quads, 4, c, cut);
  return cut;
}

}  // namespace ivmesh
