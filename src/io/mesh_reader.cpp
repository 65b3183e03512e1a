#include "io/mesh_reader.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/error.hpp"
#include "io/mesh_io_detail.hpp"

namespace ivmesh {

namespace detail {

FileBytes read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path + ": cannot open (" + std::strerror(errno) + ")");
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  if (end < 0) throw input_error(path + ": cannot read (not a regular file?)");
  in.seekg(0, std::ios::beg);
  FileBytes f;
  f.size = size_t(end);
  f.bytes.reset(new char[f.size + 1]);
  if (f.size > 0 && !in.read(f.bytes.get(), std::streamsize(f.size))) throw input_error(path + ": read failed");
  f.bytes[f.size] = '\0';
  return f;
}

void throw_bad_vertex(const std::string& path, uint64_t element, int64_t vertex, size_t nverts,
                      const std::string& where) {
  throw input_error(path + ": element " + std::to_string(element) + " refers to vertex " +
                    std::to_string(vertex) + ", but there are only " + std::to_string(nverts) + " vertices" +
                    (where.empty() ? "" : " (" + where + ")"));
}

}  // namespace detail

bool is_mesh_read_extension(const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  return ext == ".vtu" || ext == ".msh" || ext == ".mesh";
}

Mesh read_mesh(const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".vtu") return detail::read_vtu(path);
  if (ext == ".msh") return detail::read_msh(path);
  if (ext == ".mesh") return detail::read_medit(path);
  throw usage_error(path + ": cannot read mesh format '" + ext + "' (readable: .vtu, .msh, .mesh)");
}

}  // namespace ivmesh
