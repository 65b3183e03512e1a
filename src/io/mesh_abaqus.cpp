// Abaqus .inp: *NODE, then volume elements as *ELEMENT TYPE=C3D4 / C3D8 with ELSET=REGION<N> (one
// block per region and type; a negative region is REGION_M<N>), then boundary faces as
// *ELEMENT TYPE=S3 / S4 with ELSET named for the tag: ISO1, ISO2, OUTER, VOLUME_EDGE (TAG<N> for
// other values). Node numbers are 1-based; element numbers are the global element index + 1 (tets,
// hexes, triangles, quads), unique across blocks. C3D4 and C3D8 vertex orders equal VTK's.
#include <algorithm>
#include <string>

#include "io/atomic_file.hpp"
#include "io/mesh_io_detail.hpp"

namespace ivmesh::detail {

namespace {

std::string set_name(bool volume, int32_t v) {
  const std::string n = v < 0 ? "_M" + std::to_string(-int64_t(v)) : std::to_string(v);
  if (volume) return "REGION" + n;
  switch (v) {
    case 1: return "ISO1";
    case 2: return "ISO2";
    case 3: return "OUTER";
    case 4: return "VOLUME_EDGE";
    default: return "TAG" + n;
  }
}

void write_blocks(OutBuf& o, const char* type, bool volume, const std::vector<uint32_t>& conn, size_t per,
                  const std::vector<int32_t>& val, uint64_t base) {
  const size_t n = conn.size() / per;
  if (n == 0) return;
  auto v = [&](size_t e) { return e < val.size() ? val[e] : 0; };
  std::vector<int32_t> values;
  for (size_t e = 0; e < n; ++e) values.push_back(v(e));
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  for (const int32_t g : values) {
    o.put("*ELEMENT, TYPE=").put(type).put(", ELSET=").put(set_name(volume, g)).put('\n');
    for (size_t e = 0; e < n; ++e) {
      if (v(e) != g) continue;
      o.num(base + e);
      for (size_t k = 0; k < per; ++k) o.put(", ").num(uint64_t(conn[e * per + k]) + 1);
      o.put('\n');
    }
  }
}

}  // namespace

void write_abaqus(const std::string& path, const Mesh& mesh) {
  AtomicFile file(path);
  OutBuf o(file.stream());
  o.put("*HEADING\nivmesh mesh\n*NODE\n");
  const size_t nv = mesh.num_vertices();
  for (size_t i = 0; i < nv; ++i)
    o.num(uint64_t(i + 1)).put(", ").num(mesh.x[i]).put(", ").num(mesh.y[i]).put(", ").num(mesh.z[i]).put('\n');
  const uint64_t nt = mesh.num_tets(), nh = mesh.num_hexes(), nf3 = mesh.num_tris();
  write_blocks(o, "C3D4", true, mesh.tets, 4, mesh.tet_region, 1);
  write_blocks(o, "C3D8", true, mesh.hexes, 8, mesh.hex_region, 1 + nt);
  write_blocks(o, "S3", false, mesh.tris, 3, mesh.tri_tag, 1 + nt + nh);
  write_blocks(o, "S4", false, mesh.quads, 4, mesh.quad_tag, 1 + nt + nh + nf3);
  o.flush();
  file.commit();
}

}  // namespace ivmesh::detail
