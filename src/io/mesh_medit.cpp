// MEDIT .mesh (ASCII): MeshVersionFormatted 2, Dimension 3, 1-based indices, a reference per entry
// (0 for vertices, the region for volume elements, the boundary tag for faces). MEDIT's hexahedron
// and tetrahedron vertex orders are VTK's, so connectivity is written as stored.
// Labels mode (Mesh::has_label_pairs): a tetrahedron's reference is its label and a triangle's its
// interface number (Mesh::tri_tag); MEDIT has no place for the label pair, so the writer lists the
// numbers in comment lines before Triangles, "# ivmesh interface N labels A B" (other readers skip
// them), from which the reader restores tri_labels when every triangle's number is listed.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/mesh_io_detail.hpp"

namespace ivmesh::detail {

namespace {

void write_block(OutBuf& o, const char* keyword, const std::vector<uint32_t>& conn, size_t per,
                 const std::vector<int32_t>& ref) {
  const size_t n = conn.size() / per;
  if (n == 0) return;
  o.put(keyword).put('\n').num(uint64_t(n)).put('\n');
  for (size_t e = 0; e < n; ++e) {
    for (size_t k = 0; k < per; ++k) o.num(uint64_t(conn[e * per + k]) + 1).put(' ');
    o.num(e < ref.size() ? ref[e] : 0).put('\n');
  }
}

// "# ivmesh interface N labels A B", one line per interface number, ascending.
void write_interfaces(OutBuf& o, const Mesh& mesh) {
  std::map<int32_t, std::pair<int32_t, int32_t>> by_number;
  for (size_t t = 0; t < mesh.num_tris() && 2 * t + 1 < mesh.tri_labels.size(); ++t)
    by_number.emplace(t < mesh.tri_tag.size() ? mesh.tri_tag[t] : 0,
                      std::pair{mesh.tri_labels[2 * t], mesh.tri_labels[2 * t + 1]});
  o.put("# ivmesh labels: tetrahedron reference = label, triangle reference = interface number\n");
  for (const auto& [n, p] : by_number)
    o.put("# ivmesh interface ").num(n).put(" labels ").num(p.first).put(' ').num(p.second).put('\n');
}

}  // namespace

void write_medit(const std::string& path, const Mesh& mesh) {
  AtomicFile file(path);
  OutBuf o(file.stream());
  o.put("MeshVersionFormatted 2\nDimension 3\n");
  const size_t nv = mesh.num_vertices();
  o.put("Vertices\n").num(uint64_t(nv)).put('\n');
  for (size_t i = 0; i < nv; ++i)
    o.num(mesh.x[i]).put(' ').num(mesh.y[i]).put(' ').num(mesh.z[i]).put(" 0\n");
  write_block(o, "Tetrahedra", mesh.tets, 4, mesh.tet_region);
  write_block(o, "Hexahedra", mesh.hexes, 8, mesh.hex_region);
  if (mesh.has_label_pairs()) write_interfaces(o, mesh);
  write_block(o, "Triangles", mesh.tris, 3, mesh.tri_tag);
  write_block(o, "Quadrilaterals", mesh.quads, 4, mesh.quad_tag);
  o.put("End\n");
  o.flush();
  file.commit();
}

namespace {

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// Sections ivmesh does not keep but knows the shape of: tokens per entry (dimension-dependent
// ones are computed by the caller).
int skip_width(std::string_view kw, int dim) {
  struct K {
    const char* name;
    int width;  // -1: dim, -2: dim+1
  };
  static const K kKnown[] = {{"Edges", 3},          {"Corners", 1},          {"RequiredVertices", 1},
                             {"Ridges", 1},         {"RequiredEdges", 1},    {"RequiredTriangles", 1},
                             {"RequiredQuadrilaterals", 1},                  {"Normals", -1},
                             {"Tangents", -1},      {"NormalAtVertices", 2}, {"TangentAtVertices", 2},
                             {"Prisms", 7},         {"Pyramids", 6},         {"Identifier", 0}};
  for (const auto& k : kKnown)
    if (iequals(kw, k.name)) return k.width == -1 ? dim : k.width;
  return -3;
}

// The writer's "# ivmesh interface N labels A B" comments into tri_labels, when they name every
// triangle's reference.
void read_interfaces(std::string_view text, Mesh& m) {
  static constexpr std::string_view kMark = "# ivmesh interface ";
  std::map<int32_t, std::pair<int32_t, int32_t>> by_number;
  for (size_t at = text.find(kMark); at != std::string_view::npos; at = text.find(kMark, at + 1)) {
    if (at > 0 && text[at - 1] != '\n') continue;
    const size_t eol = std::min(text.find('\n', at), text.size());
    const std::string line(text.substr(at + kMark.size(), eol - at - kMark.size()));
    int n = 0, a = 0, b = 0;
    if (std::sscanf(line.c_str(), "%d labels %d %d", &n, &a, &b) == 3) by_number[n] = {a, b};
  }
  if (by_number.empty() || m.tri_tag.empty()) return;
  std::vector<int32_t> pairs;
  for (const int32_t t : m.tri_tag) {
    const auto it = by_number.find(t);
    if (it == by_number.end()) return;
    pairs.insert(pairs.end(), {it->second.first, it->second.second});
  }
  m.tri_labels = std::move(pairs);
}

}  // namespace

Mesh read_medit(const std::string& path) {
  const FileBytes file = read_whole_file(path);
  const std::string_view text = file.view();
  Tokenizer t(path, text, '#');
  Mesh m;
  int dim = 3;
  bool have_version = false, have_vertices = false, have_end = false;
  auto read_elements = [&](const char* what, size_t per, std::vector<uint32_t>& conn, std::vector<int32_t>& ref) {
    const size_t n = t.count("element count", 2 * (per + 1));
    const size_t base = conn.size() / per;
    conn.reserve(conn.size() + n * per);
    ref.reserve(ref.size() + n);
    for (size_t e = 0; e < n; ++e) {
      for (size_t k = 0; k < per; ++k) {
        const int64_t v = t.integer("a vertex index");
        if (have_vertices && (v < 1 || uint64_t(v) > m.num_vertices()))
          throw_bad_vertex(path, base + e + 1, v, m.num_vertices(), std::string(what) + " section");
        if (v < 1 || v > int64_t(UINT32_MAX))
          t.fail(std::string(what) + " " + std::to_string(base + e + 1) + ": vertex index " + std::to_string(v) +
                 " out of range");
        conn.push_back(uint32_t(v - 1));
      }
      const int64_t r = t.integer("a reference");
      if (r < INT32_MIN || r > INT32_MAX) t.fail("reference " + std::to_string(r) + " out of range");
      ref.push_back(int32_t(r));
    }
  };
  while (!t.at_end()) {
    const std::string_view kw = t.next("a keyword");
    if (iequals(kw, "MeshVersionFormatted")) {
      const int64_t v = t.integer("the version");
      if (v < 1 || v > 4) t.fail("unsupported MeshVersionFormatted " + std::to_string(v));
      have_version = true;
    } else if (iequals(kw, "MeshVersionUnformatted")) {
      t.fail("binary MEDIT (.meshb) is not supported");
    } else if (iequals(kw, "Dimension")) {
      const int64_t d = t.integer("the dimension");
      if (d != 2 && d != 3) t.fail("Dimension must be 2 or 3, not " + std::to_string(d));
      dim = int(d);
    } else if (iequals(kw, "Vertices")) {
      if (have_vertices) t.fail("a second Vertices section");
      const size_t n = t.count("vertex count", size_t(2 * (dim + 1)));
      m.x.resize(n);
      m.y.resize(n);
      m.z.resize(n, 0.0);
      for (size_t i = 0; i < n; ++i) {
        m.x[i] = t.real("a coordinate");
        m.y[i] = t.real("a coordinate");
        if (dim == 3) m.z[i] = t.real("a coordinate");
        t.integer("a vertex reference");
      }
      have_vertices = true;
    } else if (iequals(kw, "Tetrahedra")) {
      read_elements("Tetrahedra", 4, m.tets, m.tet_region);
    } else if (iequals(kw, "Hexahedra")) {
      read_elements("Hexahedra", 8, m.hexes, m.hex_region);
    } else if (iequals(kw, "Triangles")) {
      read_elements("Triangles", 3, m.tris, m.tri_tag);
    } else if (iequals(kw, "Quadrilaterals")) {
      read_elements("Quadrilaterals", 4, m.quads, m.quad_tag);
    } else if (iequals(kw, "End")) {
      have_end = true;
      break;
    } else {
      const int w = skip_width(kw, dim);
      if (w < -2) t.fail("unknown MEDIT keyword '" + std::string(kw.substr(0, 40)) + "'");
      if (w == 0) {
        t.skip_line();
        continue;
      }
      const size_t n = t.count("entry count", size_t(2 * w));
      for (size_t i = 0; i < n * size_t(w); ++i) t.next("a value");
    }
  }
  if (!have_version) throw input_error(path + ": not a MEDIT mesh (no MeshVersionFormatted)");
  if (!have_vertices) throw input_error(path + ": no Vertices section");
  if (!have_end) throw input_error(path + ": no End keyword (truncated file?)");
  // Elements listed before the vertices were only range-checked; check them now.
  const size_t nv = m.num_vertices();
  auto check = [&](const char* what, const std::vector<uint32_t>& conn, size_t per) {
    for (size_t i = 0; i < conn.size(); ++i)
      if (conn[i] >= nv) throw_bad_vertex(path, i / per + 1, int64_t(conn[i]) + 1, nv, std::string(what) + " section");
  };
  check("Tetrahedra", m.tets, 4);
  check("Hexahedra", m.hexes, 8);
  check("Triangles", m.tris, 3);
  check("Quadrilaterals", m.quads, 4);
  read_interfaces(text, m);
  return m;
}

}  // namespace ivmesh::detail
