// Abaqus .inp: *NODE, then volume elements as *ELEMENT TYPE=C3D4 / C3D8 with ELSET=REGION<N> (one
// block per region and type; a negative region is REGION_M<N>), then the boundary as element-based
// surfaces, *SURFACE, TYPE=ELEMENT, NAME=<tag name> (ISO1, ISO2, OUTER, VOLUME_EDGE, TAG<N> for other
// values), one "element, face" line per boundary face: Abaqus users put loads and contact on those,
// and un-sectioned shell elements would be an error in a model. Face labels follow Abaqus: C3D4
// S1=(1,2,3) S2=(1,4,2) S3=(2,4,3) S4=(3,4,1); C3D8 S1=(1,2,3,4) S2=(5,8,7,6) S3=(1,5,6,2)
// S4=(2,6,7,3) S5=(3,7,8,4) S6=(4,8,5,1). Faces that lie on no volume element (a surface mesh) are
// written as *ELEMENT TYPE=S3 / S4 with ELSET named for the tag, as before. Node numbers are 1-based;
// element numbers are the global element index + 1 (tets, hexes, then any S3/S4), unique across
// blocks. C3D4 and C3D8 vertex orders equal VTK's.
// Labels mode (Mesh::has_label_pairs): the element sets are ELSET=label_N, and the triangles form
// one surface per label pair, *SURFACE, TYPE=ELEMENT, NAME=interface_A_B (A < B, 0 = outside), on
// the faces of region A's tets (of B's when A is 0), so each surface's normal points out of A, the
// way the triangles are oriented.
#include <algorithm>
#include <array>
#include <string>

#include "io/atomic_file.hpp"
#include "io/mesh_io_detail.hpp"

namespace ivmesh::detail {

namespace {

std::string set_name(bool volume, int32_t v, bool labels = false) {
  const std::string n = v < 0 ? "_M" + std::to_string(-int64_t(v)) : std::to_string(v);
  if (volume) return (labels ? "label_" : "REGION") + n;
  switch (v) {
    case 1: return "ISO1";
    case 2: return "ISO2";
    case 3: return "OUTER";
    case 4: return "VOLUME_EDGE";
    default: return "TAG" + n;
  }
}

int32_t value_at(const std::vector<int32_t>& val, size_t e) { return e < val.size() ? val[e] : 0; }

// Writes the elements e with keep[e] (all when keep is empty), one block per value.
void write_blocks(OutBuf& o, const char* type, bool volume, const std::vector<uint32_t>& conn, size_t per,
                  const std::vector<int32_t>& val, uint64_t base, const std::vector<uint8_t>& keep = {},
                  bool labels = false) {
  const size_t n = conn.size() / per;
  auto kept = [&](size_t e) { return keep.empty() || keep[e]; };
  std::vector<int32_t> values;
  for (size_t e = 0; e < n; ++e)
    if (kept(e)) values.push_back(value_at(val, e));
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  uint64_t number = base;
  std::vector<uint64_t> numbers(n);
  for (size_t e = 0; e < n; ++e) numbers[e] = kept(e) ? number++ : 0;
  for (const int32_t g : values) {
    o.put("*ELEMENT, TYPE=").put(type).put(", ELSET=").put(set_name(volume, g, labels)).put('\n');
    for (size_t e = 0; e < n; ++e) {
      if (!kept(e) || value_at(val, e) != g) continue;
      o.num(numbers[e]);
      for (size_t k = 0; k < per; ++k) o.put(", ").num(uint64_t(conn[e * per + k]) + 1);
      o.put('\n');
    }
  }
}

using FaceKey = std::array<uint32_t, 4>;  // sorted vertices; a triangle's 4th is UINT32_MAX

FaceKey key_of(const uint32_t* v, size_t n) {
  FaceKey k{v[0], v[1], v[2], n == 4 ? v[3] : UINT32_MAX};
  std::sort(k.begin(), k.end());
  return k;
}

// For each boundary face (conn, `per` vertices each): the 1-based element number and face label
// (1..) of a volume element having it as a face, or {0, 0} when none has. With `want` (labels
// mode), only an element whose region is want[face] counts.
struct FaceOwner {
  uint64_t element = 0;
  int label = 0;
};

std::vector<FaceOwner> find_owners(const std::vector<uint32_t>& faces, size_t per, const std::vector<uint32_t>& cells,
                                   size_t cell_per, const int (*table)[4], int nfaces, uint64_t base, size_t nv,
                                   const std::vector<int32_t>& want = {}, const std::vector<int32_t>& region = {}) {
  const size_t nf = faces.size() / per;
  std::vector<std::pair<FaceKey, size_t>> keys(nf);
  std::vector<uint8_t> on_face(nv, 0);  // only cells with all face vertices on the boundary are looked up
  for (size_t f = 0; f < nf; ++f) {
    keys[f] = {key_of(&faces[f * per], per), f};
    for (size_t k = 0; k < per; ++k) on_face[faces[f * per + k]] = 1;
  }
  std::sort(keys.begin(), keys.end());
  std::vector<FaceOwner> owner(nf);
  for (size_t c = 0; c < cells.size() / cell_per; ++c) {
    const uint32_t* v = &cells[c * cell_per];
    for (int s = 0; s < nfaces; ++s) {
      uint32_t fv[4];
      bool all_on = true;
      for (size_t k = 0; k < per; ++k) all_on = all_on && on_face[fv[k] = v[table[s][k]]];
      if (!all_on) continue;
      const FaceKey key = key_of(fv, per);
      auto it = std::lower_bound(keys.begin(), keys.end(), std::make_pair(key, size_t(0)));
      for (; it != keys.end() && it->first == key; ++it)
        if (owner[it->second].element == 0 && (want.empty() || value_at(region, c) == want[it->second]))
          owner[it->second] = {base + c, s + 1};
    }
  }
  return owner;
}

constexpr int kTetFaces[4][4] = {{0, 1, 2, -1}, {0, 3, 1, -1}, {1, 3, 2, -1}, {2, 3, 0, -1}};
constexpr int kHexFaces[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1}, {1, 5, 6, 2}, {2, 6, 7, 3}, {3, 7, 4, 0}};

// One *SURFACE per tag over the owned faces of both kinds, in face order.
void write_surfaces(OutBuf& o, const Mesh& mesh, const std::vector<FaceOwner>& tri, const std::vector<FaceOwner>& quad) {
  std::vector<int32_t> tags;
  for (size_t f = 0; f < tri.size(); ++f)
    if (tri[f].element) tags.push_back(value_at(mesh.tri_tag, f));
  for (size_t f = 0; f < quad.size(); ++f)
    if (quad[f].element) tags.push_back(value_at(mesh.quad_tag, f));
  std::sort(tags.begin(), tags.end());
  tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  for (const int32_t t : tags) {
    o.put("*SURFACE, TYPE=ELEMENT, NAME=").put(set_name(false, t)).put('\n');
    auto lines = [&](const std::vector<FaceOwner>& owner, const std::vector<int32_t>& tag) {
      for (size_t f = 0; f < owner.size(); ++f)
        if (owner[f].element && value_at(tag, f) == t) o.num(owner[f].element).put(", S").num(owner[f].label).put('\n');
    };
    lines(tri, mesh.tri_tag);
    lines(quad, mesh.quad_tag);
  }
}

// Labels mode: one *SURFACE per label pair (sorted) over the owned triangles, in face order.
void write_interface_surfaces(OutBuf& o, const Mesh& mesh, const std::vector<FaceOwner>& tri) {
  auto pair_of = [&](size_t t) { return std::pair{mesh.tri_labels[2 * t], mesh.tri_labels[2 * t + 1]}; };
  std::vector<std::pair<int32_t, int32_t>> pairs;
  for (size_t f = 0; f < tri.size(); ++f)
    if (tri[f].element) pairs.push_back(pair_of(f));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  for (const auto& p : pairs) {
    o.put("*SURFACE, TYPE=ELEMENT, NAME=interface_").num(p.first).put('_').num(p.second).put('\n');
    for (size_t f = 0; f < tri.size(); ++f)
      if (tri[f].element && pair_of(f) == p) o.num(tri[f].element).put(", S").num(tri[f].label).put('\n');
  }
}

// Labels mode: the region whose tet owns each triangle's surface face (A, or B when A is 0).
std::vector<int32_t> owning_labels(const Mesh& mesh) {
  std::vector<int32_t> want(mesh.num_tris());
  for (size_t t = 0; t < want.size(); ++t) {
    const int32_t a = mesh.tri_labels[2 * t], b = mesh.tri_labels[2 * t + 1];
    want[t] = a != 0 ? a : b;
  }
  return want;
}

std::vector<uint8_t> unowned(const std::vector<FaceOwner>& owner) {
  std::vector<uint8_t> keep(owner.size());
  for (size_t f = 0; f < owner.size(); ++f) keep[f] = owner[f].element == 0;
  return keep;
}

}  // namespace

void write_abaqus(const std::string& path, const Mesh& mesh) {
  const size_t nv = mesh.num_vertices();
  const uint64_t nt = mesh.num_tets(), nh = mesh.num_hexes();
  // Labels mode needs a pair for every triangle; otherwise the ordinary tag surfaces.
  const bool labels = mesh.has_label_pairs() && mesh.tri_labels.size() == 2 * mesh.num_tris();
  const auto tri_owner = labels ? find_owners(mesh.tris, 3, mesh.tets, 4, kTetFaces, 4, 1, nv, owning_labels(mesh),
                                              mesh.tet_region)
                                : find_owners(mesh.tris, 3, mesh.tets, 4, kTetFaces, 4, 1, nv);
  const auto quad_owner = find_owners(mesh.quads, 4, mesh.hexes, 8, kHexFaces, 6, 1 + nt, nv);
  const std::vector<uint8_t> loose_tris = unowned(tri_owner), loose_quads = unowned(quad_owner);
  const uint64_t nloose_tris = uint64_t(std::count(loose_tris.begin(), loose_tris.end(), 1));

  AtomicFile file(path);
  OutBuf o(file.stream());
  o.put("*HEADING\nivmesh mesh\n*NODE\n");
  for (size_t i = 0; i < nv; ++i)
    o.num(uint64_t(i + 1)).put(", ").num(mesh.x[i]).put(", ").num(mesh.y[i]).put(", ").num(mesh.z[i]).put('\n');
  write_blocks(o, "C3D4", true, mesh.tets, 4, mesh.tet_region, 1, {}, labels);
  write_blocks(o, "C3D8", true, mesh.hexes, 8, mesh.hex_region, 1 + nt, {}, labels);
  write_blocks(o, "S3", false, mesh.tris, 3, mesh.tri_tag, 1 + nt + nh, loose_tris);
  write_blocks(o, "S4", false, mesh.quads, 4, mesh.quad_tag, 1 + nt + nh + nloose_tris, loose_quads);
  if (labels) {
    write_surfaces(o, mesh, {}, quad_owner);
    write_interface_surfaces(o, mesh, tri_owner);
  } else {
    write_surfaces(o, mesh, tri_owner, quad_owner);
  }
  o.flush();
  file.commit();
}

}  // namespace ivmesh::detail
