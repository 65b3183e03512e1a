#include "io/mesh_writer.hpp"

#include <cctype>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/mesh_io_detail.hpp"

namespace ivmesh {

namespace detail {

std::string lower_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace detail

namespace {

// Labels mode (core/mesh.hpp): a pair A < B per triangle, and tri_tag the pair's interface number,
// one number per pair (MEDIT keeps only the number).
template <class Bad>
void check_label_pairs(const Mesh& mesh, Bad bad) {
  if (mesh.tri_labels.size() != 2 * mesh.num_tris()) bad("label pair count differs from the triangle count");
  std::map<int32_t, std::pair<int32_t, int32_t>> by_number;
  for (size_t t = 0; t < mesh.num_tris(); ++t) {
    const std::pair<int32_t, int32_t> p{mesh.tri_labels[2 * t], mesh.tri_labels[2 * t + 1]};
    if (p.first < 0 || p.first >= p.second)
      bad("triangle " + std::to_string(t) + " has a label pair that is not 0 <= A < B");
    const int32_t n = t < mesh.tri_tag.size() ? mesh.tri_tag[t] : 0;
    if (by_number.emplace(n, p).first->second != p)
      bad("interface number " + std::to_string(n) + " stands for two label pairs");
  }
}

}  // namespace

bool is_mesh_write_extension(const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  for (const char* e : {".vtu", ".msh", ".mesh", ".inp", ".xdmf", ".off", ".stl", ".ply", ".obj"})
    if (ext == e) return true;
  return false;
}

void write_mesh(const std::string& path, const Mesh& mesh, const MeshWriteOptions& options) {
  const std::string ext = detail::lower_extension(path);
  // The writers trust the mesh; a malformed one is a bug upstream, caught here before any file exists.
  const size_t nv = mesh.num_vertices();
  auto bad = [&](const std::string& why) { throw internal_error(path + ": cannot write a malformed mesh: " + why); };
  if (mesh.y.size() != nv || mesh.z.size() != nv) bad("x, y and z differ in length");
  if (nv > size_t(UINT32_MAX)) bad("too many vertices");
  struct Part {
    const char* name;
    const std::vector<uint32_t>& conn;
    size_t per;
    const std::vector<int32_t>& val;
  };
  const Part parts[] = {{"tet", mesh.tets, 4, mesh.tet_region},
                        {"hex", mesh.hexes, 8, mesh.hex_region},
                        {"triangle", mesh.tris, 3, mesh.tri_tag},
                        {"quad", mesh.quads, 4, mesh.quad_tag}};
  for (const auto& p : parts) {
    if (p.conn.size() % p.per) bad(std::string(p.name) + " connectivity is not a multiple of " + std::to_string(p.per));
    if (!p.val.empty() && p.val.size() != p.conn.size() / p.per)
      bad(std::string(p.name) + " region/tag count differs from the element count");
    for (size_t i = 0; i < p.conn.size(); ++i)
      if (p.conn[i] >= nv)
        bad(std::string(p.name) + " " + std::to_string(i / p.per) + " refers to vertex " + std::to_string(p.conn[i]) +
            " of " + std::to_string(nv));
  }
  if (mesh.has_label_pairs()) check_label_pairs(mesh, bad);
  if (ext == ".vtu") return detail::write_vtu(path, mesh, options);
  if (ext == ".msh") return detail::write_msh(path, mesh);
  if (ext == ".mesh") return detail::write_medit(path, mesh);
  if (ext == ".inp") return detail::write_abaqus(path, mesh);
  if (ext == ".off") return detail::write_off(path, mesh);
  if (ext == ".stl") return detail::write_stl(path, mesh);
  if (ext == ".ply") return detail::write_ply(path, mesh, options);
  if (ext == ".obj") return detail::write_obj(path, mesh);
  if (ext == ".xdmf") return detail::write_xdmf(path, mesh);
  throw usage_error(path + ": unknown mesh format '" + ext +
                    "' (use .vtu, .msh, .mesh, .inp, .xdmf, .off, .stl, .ply or .obj)");
}

}  // namespace ivmesh
