// Surface formats: OFF, binary STL, PLY (binary little endian or ascii), OBJ. They hold the mesh's
// faces only (for a volume mesh: its boundary triangles and quads, in that order) over the vertices
// those faces use, renumbered in their original order. STL splits each quad (a,b,c,d) into (a,b,c)
// and (a,c,d) and stores the unit normal of each triangle (zero for a degenerate one). PLY stores
// coordinates as double; ascii PLY adds a per-face int `tag`, binary PLY does not: meshio's binary
// reader (5.x) takes the face element's properties column by column, so any property after
// `vertex_indices` is read as list counts (its IndexError). OBJ starts a group "g <tag name>"
// whenever the tag changes.
#include <cmath>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/mesh_io_detail.hpp"

namespace ivmesh::detail {

namespace {

// Faces in output order with their tags, over compacted vertex numbers.
struct Surface {
  std::vector<uint32_t> used;      // compact index -> mesh vertex
  std::vector<uint32_t> remap;     // mesh vertex -> compact index
  size_t ntri = 0, nquad = 0;
};

Surface gather(const std::string& path, const Mesh& mesh, const char* format) {
  if (mesh.tris.empty() && mesh.quads.empty())
    throw input_error(path + ": the mesh has no triangles or quads to write as " + format +
                      " (surface formats hold faces only)");
  Surface s;
  s.ntri = mesh.num_tris();
  s.nquad = mesh.num_quads();
  std::vector<uint8_t> mark(mesh.num_vertices(), 0);
  for (const uint32_t v : mesh.tris) mark[v] = 1;
  for (const uint32_t v : mesh.quads) mark[v] = 1;
  s.remap.assign(mesh.num_vertices(), UINT32_MAX);
  for (size_t i = 0; i < mark.size(); ++i)
    if (mark[i]) {
      s.remap[i] = uint32_t(s.used.size());
      s.used.push_back(uint32_t(i));
    }
  return s;
}

int32_t tri_tag(const Mesh& m, size_t f) { return f < m.tri_tag.size() ? m.tri_tag[f] : 0; }
int32_t quad_tag(const Mesh& m, size_t f) { return f < m.quad_tag.size() ? m.quad_tag[f] : 0; }

std::string tag_group(int32_t t) {
  switch (t) {
    case 1: return "iso1";
    case 2: return "iso2";
    case 3: return "outer";
    case 4: return "volume_edge";
    default: return "tag_" + std::to_string(t);
  }
}

}  // namespace

void write_off(const std::string& path, const Mesh& mesh) {
  const Surface s = gather(path, mesh, "OFF");
  AtomicFile file(path);
  OutBuf o(file.stream());
  o.put("OFF\n").num(uint64_t(s.used.size())).put(' ').num(uint64_t(s.ntri + s.nquad)).put(" 0\n");
  for (const uint32_t v : s.used) o.num(mesh.x[v]).put(' ').num(mesh.y[v]).put(' ').num(mesh.z[v]).put('\n');
  for (size_t f = 0; f < s.ntri; ++f) {
    o.put('3');
    for (int k = 0; k < 3; ++k) o.put(' ').num(s.remap[mesh.tris[3 * f + k]]);
    o.put('\n');
  }
  for (size_t f = 0; f < s.nquad; ++f) {
    o.put('4');
    for (int k = 0; k < 4; ++k) o.put(' ').num(s.remap[mesh.quads[4 * f + k]]);
    o.put('\n');
  }
  o.flush();
  file.commit();
}

void write_stl(const std::string& path, const Mesh& mesh) {
  const Surface s = gather(path, mesh, "STL");
  const uint64_t ntri = s.ntri + 2 * uint64_t(s.nquad);
  if (ntri > UINT32_MAX) throw input_error(path + ": too many triangles for binary STL");
  AtomicFile file(path);
  OutBuf o(file.stream());
  char header[80] = {};
  std::snprintf(header, sizeof header, "binary STL written by ivmesh");
  o.raw(header, 80);
  o.pod(uint32_t(ntri));
  auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
    const double ux = mesh.x[b] - mesh.x[a], uy = mesh.y[b] - mesh.y[a], uz = mesh.z[b] - mesh.z[a];
    const double vx = mesh.x[c] - mesh.x[a], vy = mesh.y[c] - mesh.y[a], vz = mesh.z[c] - mesh.z[a];
    double n[3] = {uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    float rec[12];
    for (int k = 0; k < 3; ++k) rec[k] = len > 0 ? float(n[k] / len) : 0.0f;
    const uint32_t ids[3] = {a, b, c};
    for (int j = 0; j < 3; ++j) {
      rec[3 + 3 * j] = float(mesh.x[ids[j]]);
      rec[4 + 3 * j] = float(mesh.y[ids[j]]);
      rec[5 + 3 * j] = float(mesh.z[ids[j]]);
    }
    o.raw(rec, sizeof rec);
    o.pod(uint16_t(0));
  };
  for (size_t f = 0; f < s.ntri; ++f) tri(mesh.tris[3 * f], mesh.tris[3 * f + 1], mesh.tris[3 * f + 2]);
  for (size_t f = 0; f < s.nquad; ++f) {
    const uint32_t* q = &mesh.quads[4 * f];
    tri(q[0], q[1], q[2]);
    tri(q[0], q[2], q[3]);
  }
  o.flush();
  file.commit();
}

void write_ply(const std::string& path, const Mesh& mesh, const MeshWriteOptions& options) {
  const Surface s = gather(path, mesh, "PLY");
  AtomicFile file(path);
  OutBuf o(file.stream());
  o.put("ply\nformat ").put(options.ply_ascii ? "ascii" : "binary_little_endian").put(" 1.0\n");
  o.put(options.ply_ascii ? "comment written by ivmesh; tag: 1 iso1, 2 iso2, 3 outer, 4 volume_edge\n"
                          : "comment written by ivmesh; boundary tags only in ascii PLY (--ply-ascii)\n");
  o.put("element vertex ").num(uint64_t(s.used.size())).put('\n');
  o.put("property double x\nproperty double y\nproperty double z\n");
  o.put("element face ").num(uint64_t(s.ntri + s.nquad)).put('\n');
  o.put("property list uchar int vertex_indices\n").put(options.ply_ascii ? "property int tag\n" : "");
  o.put("end_header\n");
  if (options.ply_ascii) {
    for (const uint32_t v : s.used) o.num(mesh.x[v]).put(' ').num(mesh.y[v]).put(' ').num(mesh.z[v]).put('\n');
    for (size_t f = 0; f < s.ntri; ++f) {
      o.put('3');
      for (int k = 0; k < 3; ++k) o.put(' ').num(s.remap[mesh.tris[3 * f + k]]);
      o.put(' ').num(tri_tag(mesh, f)).put('\n');
    }
    for (size_t f = 0; f < s.nquad; ++f) {
      o.put('4');
      for (int k = 0; k < 4; ++k) o.put(' ').num(s.remap[mesh.quads[4 * f + k]]);
      o.put(' ').num(quad_tag(mesh, f)).put('\n');
    }
  } else {
    for (const uint32_t v : s.used) {
      const double p[3] = {mesh.x[v], mesh.y[v], mesh.z[v]};
      o.raw(p, sizeof p);
    }
    for (size_t f = 0; f < s.ntri; ++f) {
      o.pod(uint8_t(3));
      for (int k = 0; k < 3; ++k) o.pod(int32_t(s.remap[mesh.tris[3 * f + k]]));
    }
    for (size_t f = 0; f < s.nquad; ++f) {
      o.pod(uint8_t(4));
      for (int k = 0; k < 4; ++k) o.pod(int32_t(s.remap[mesh.quads[4 * f + k]]));
    }
  }
  o.flush();
  file.commit();
}

void write_obj(const std::string& path, const Mesh& mesh) {
  const Surface s = gather(path, mesh, "OBJ");
  AtomicFile file(path);
  OutBuf o(file.stream());
  o.put("# written by ivmesh\n");
  for (const uint32_t v : s.used)
    o.put("v ").num(mesh.x[v]).put(' ').num(mesh.y[v]).put(' ').num(mesh.z[v]).put('\n');
  bool first = true;
  int32_t group = 0;
  auto start_group = [&](int32_t t) {
    if (first || t != group) o.put("g ").put(tag_group(t)).put('\n');
    first = false;
    group = t;
  };
  for (size_t f = 0; f < s.ntri; ++f) {
    start_group(tri_tag(mesh, f));
    o.put('f');
    for (int k = 0; k < 3; ++k) o.put(' ').num(uint64_t(s.remap[mesh.tris[3 * f + k]]) + 1);
    o.put('\n');
  }
  for (size_t f = 0; f < s.nquad; ++f) {
    start_group(quad_tag(mesh, f));
    o.put('f');
    for (int k = 0; k < 4; ++k) o.put(' ').num(uint64_t(s.remap[mesh.quads[4 * f + k]]) + 1);
    o.put('\n');
  }
  o.flush();
  file.commit();
}

}  // namespace ivmesh::detail
