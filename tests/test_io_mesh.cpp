// Mesh writers and readers: exact round trips through VTU (raw and base64), MSH and MEDIT, the other
// formats' shapes, atomic writes, and readers that turn garbage into input Errors.
#include <zlib.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "check/checker.hpp"
#include "core/error.hpp"
#include "core/mesh.hpp"
#include "io/base64.hpp"
#include "io/mesh_reader.hpp"
#include "io/mesh_writer.hpp"
#include "label_mesh.hpp"
#include "mesh_validity.hpp"

using namespace ivmesh;
namespace fs = std::filesystem;

namespace {

fs::path make_temp_dir() {
  static int counter = 0;
  std::random_device rd;
  const fs::path p = fs::temp_directory_path() /
                     ("ivmesh_io_mesh_" + std::to_string(rd()) + "_" + std::to_string(counter++));
  fs::create_directories(p);
  return p;
}

struct TempDir {
  fs::path path = make_temp_dir();
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
  size_t count() const { return size_t(std::distance(fs::directory_iterator(path), fs::directory_iterator())); }
};

// Unit cube split into 6 positive tets around the 0-6 diagonal; boundary triangles tagged 1 on
// the z = 0 and z = 1 faces, 4 elsewhere. Coordinates are perturbed by awkward doubles so the
// round trip must be bit-exact to pass.
Mesh tet_cube() {
  Mesh m;
  const double e = 1.0 / 3.0;
  m.add_vertex(0, 0, 0);
  m.add_vertex(1 + 1e-17 * 3, 0, 0);
  m.add_vertex(1, 1, 0.1);
  m.add_vertex(0, 1, -0.0);
  m.add_vertex(e * 1e-300, 0, 1);
  m.add_vertex(1, 2.5e17 / 2.5e17, 1 + e * 1e-10);
  m.add_vertex(1, 1, 1);
  m.add_vertex(-e * 1e-5, 1, 1);
  m.tets = {0, 1, 2, 6, 0, 2, 3, 6, 0, 3, 7, 6, 0, 7, 4, 6, 0, 4, 5, 6, 0, 5, 1, 6};
  m.tet_region = {1, 1, 1, 2, 2, 2};
  m.tris = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
  m.tri_tag = {1, 1, 1, 1, 4, 4, 4, 4, 4, 4, 4, 4};
  return m;
}

// Two unit hexes side by side along x (regions 3 and 5) with their 10 boundary quads.
Mesh hex_pair() {
  Mesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) m.add_vertex(i * 0.7, j * 1.1, k * 0.3);
  auto id = [](int i, int j, int k) { return uint32_t(i + 3 * (j + 2 * k)); };
  for (int i = 0; i < 2; ++i) {
    const uint32_t h[8] = {id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0),
                           id(i, 0, 1), id(i + 1, 0, 1), id(i + 1, 1, 1), id(i, 1, 1)};
    m.hexes.insert(m.hexes.end(), h, h + 8);
  }
  m.hex_region = {3, 5};
  for (int i = 0; i < 2; ++i) {
    const uint32_t q[5][4] = {{id(i, 0, 0), id(i, 1, 0), id(i + 1, 1, 0), id(i + 1, 0, 0)},
                              {id(i, 0, 1), id(i + 1, 0, 1), id(i + 1, 1, 1), id(i, 1, 1)},
                              {id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 0, 1), id(i, 0, 1)},
                              {id(i, 1, 0), id(i, 1, 1), id(i + 1, 1, 1), id(i + 1, 1, 0)},
                              {i == 0 ? id(0, 0, 0) : id(2, 0, 0), i == 0 ? id(0, 0, 1) : id(2, 1, 0),
                               i == 0 ? id(0, 1, 1) : id(2, 1, 1), i == 0 ? id(0, 1, 0) : id(2, 0, 1)}};
    for (const auto& f : q) m.quads.insert(m.quads.end(), f, f + 4);
    for (int f = 0; f < 5; ++f) m.quad_tag.push_back(f < 2 ? 2 : 4);
  }
  return m;
}

// A closed triangle surface (a tetrahedron's four faces), no volume elements.
Mesh tri_surface() {
  Mesh m;
  m.add_vertex(0, 0, 0);
  m.add_vertex(1, 0, 0);
  m.add_vertex(0, 1, 0);
  m.add_vertex(0, 0, 1);
  m.tris = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
  m.tri_tag = {1, 1, 1, 1};
  return m;
}


std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::string& p, const std::string& data) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(data.data(), std::streamsize(data.size()));
}

// Reading must either succeed or throw an input Error; anything else (a crash, bad_alloc, another
// exception type) fails the test. Returns true when it threw.
bool read_fails_cleanly(const std::string& p) {
  try {
    (void)read_mesh(p);
    return false;
  } catch (const Error& e) {
    INFO(e.what());
    CHECK(e.kind() == ErrorKind::input);
    CHECK(std::string(e.what()).find(p) != std::string::npos);
    return true;
  }
}

struct Case {
  const char* name;
  Mesh (*make)();
};
const Case kCases[] = {{"tet cube", tet_cube}, {"hex pair", hex_pair}, {"triangle surface", tri_surface}};

}  // namespace

TEST_CASE("mesh round trips exactly through vtu, vtu base64, msh and medit", "[io][mesh]") {
  TempDir dir;
  for (const auto& c : kCases) {
    const Mesh m = c.make();
    for (const std::string ext : {".vtu", ".raw.vtu", ".b64.vtu", ".msh", ".mesh", ".MESH"}) {
      INFO(c.name << " " << ext);
      const std::string p = dir.file(std::string("m") + ext);
      MeshWriteOptions o;
      o.vtu_base64 = ext == ".b64.vtu";
      o.vtu_compress = ext != ".raw.vtu";
      write_mesh(p, m, o);
      require_same_mesh(m, read_mesh(p));
      // Deterministic: writing again gives the same bytes.
      const std::string first = slurp(p);
      write_mesh(p, m, o);
      CHECK(slurp(p) == first);
    }
  }
}

TEST_CASE("vtu uses the documented layout", "[io][mesh]") {
  TempDir dir;
  const std::string p = dir.file("a.vtu");
  write_mesh(p, tet_cube());
  const std::string s = slurp(p);
  CHECK(s.find("byte_order=\"LittleEndian\"") != std::string::npos);
  CHECK(s.find("header_type=\"UInt64\"") != std::string::npos);
  CHECK(s.find("<AppendedData encoding=\"raw\">") != std::string::npos);
  CHECK(s.find("Name=\"region\"") != std::string::npos);
  CHECK(s.find("Name=\"tag\"") != std::string::npos);
  CHECK(s.find("Name=\"dim\"") != std::string::npos);
  CHECK(s.find("NumberOfCells=\"18\"") != std::string::npos);
  CHECK(s.find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos);
  MeshWriteOptions raw;
  raw.vtu_compress = false;
  write_mesh(p, tet_cube(), raw);
  CHECK(slurp(p).find("compressor=") == std::string::npos);
  CHECK(slurp(p).size() > s.size());
  const std::string pb = dir.file("b.vtu");
  MeshWriteOptions o;
  o.vtu_base64 = true;
  write_mesh(pb, tet_cube(), o);
  const std::string sb = slurp(pb);
  CHECK(sb.find("format=\"binary\"") != std::string::npos);
  CHECK(sb.find("AppendedData") == std::string::npos);
}

TEST_CASE("msh has physical names, entities and element blocks", "[io][mesh]") {
  TempDir dir;
  const std::string p = dir.file("a.msh");
  write_mesh(p, tet_cube());
  const std::string s = slurp(p);
  CHECK(s.rfind("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n", 0) == 0);
  CHECK(s.find("3 1 \"region_1\"") != std::string::npos);
  CHECK(s.find("3 2 \"region_2\"") != std::string::npos);
  CHECK(s.find("2 1 \"iso1\"") != std::string::npos);
  CHECK(s.find("2 4 \"volume_edge\"") != std::string::npos);
  CHECK(s.find("$Entities\n0 0 2 2\n") != std::string::npos);
  // Non-positive regions are shifted to positive physical tags but keep their value by name.
  Mesh m = tet_cube();
  m.tet_region = {0, 0, -3, -3, 7, 7};
  write_mesh(p, m);
  CHECK(slurp(p).find("\"region_-3\"") != std::string::npos);
  require_same_mesh(m, read_mesh(p));
}

TEST_CASE("other formats have the expected shape", "[io][mesh]") {
  TempDir dir;
  const Mesh cube = tet_cube();
  const Mesh hexes = hex_pair();
  // STL: 80-byte header, count, 50 bytes a triangle; quads become two triangles.
  write_mesh(dir.file("c.stl"), cube);
  CHECK(fs::file_size(dir.file("c.stl")) == 84 + 50 * 12);
  write_mesh(dir.file("h.stl"), hexes);
  CHECK(fs::file_size(dir.file("h.stl")) == 84 + 50 * 20);
  {
    const std::string s = slurp(dir.file("c.stl"));
    float n[3];
    std::memcpy(n, s.data() + 84, 12);  // first face (0,2,1) lies in z≈0 and points down
    CHECK(n[2] < -0.9f);
  }
  // OFF over the used vertices.
  write_mesh(dir.file("h.off"), hexes);
  CHECK(slurp(dir.file("h.off")).rfind("OFF\n12 10 0\n", 0) == 0);
  // PLY binary and ascii with a face tag.
  write_mesh(dir.file("c.ply"), cube);
  const std::string ply = slurp(dir.file("c.ply"));
  CHECK(ply.find("format binary_little_endian 1.0") != std::string::npos);
  CHECK(ply.find("property int tag") == std::string::npos);  // meshio reads binary faces with no other property
  const size_t body = ply.find("end_header\n") + 11;
  CHECK(ply.size() - body == 8 * 24 + 12 * (1 + 12));
  MeshWriteOptions o;
  o.ply_ascii = true;
  write_mesh(dir.file("a.ply"), cube, o);
  CHECK(slurp(dir.file("a.ply")).find("format ascii 1.0") != std::string::npos);
  CHECK(slurp(dir.file("a.ply")).find("property int tag") != std::string::npos);
  // OBJ groups by tag, 1-based faces.
  write_mesh(dir.file("c.obj"), cube);
  const std::string obj = slurp(dir.file("c.obj"));
  CHECK(obj.find("g iso1\nf 1 3 2\n") != std::string::npos);
  CHECK(obj.find("g volume_edge\n") != std::string::npos);
  // Abaqus: element sets per region and tag.
  write_mesh(dir.file("c.inp"), cube);
  const std::string inp = slurp(dir.file("c.inp"));
  CHECK(inp.find("*ELEMENT, TYPE=C3D4, ELSET=REGION1") != std::string::npos);
  // The boundary as element-face surfaces, not shell elements. The cube's y = 1 and x = 0 sides are
  // cut along the other diagonal than the tets' (4 triangles on no tet's face): those stay S3.
  CHECK(inp.find("*SURFACE, TYPE=ELEMENT, NAME=ISO1\n") != std::string::npos);
  CHECK(inp.find("*SURFACE, TYPE=ELEMENT, NAME=VOLUME_EDGE\n") != std::string::npos);
  CHECK(inp.find("TYPE=S3, ELSET=ISO1") == std::string::npos);
  CHECK(inp.find("*ELEMENT, TYPE=S3, ELSET=VOLUME_EDGE\n7, 3, 4, 8\n8, 3, 8, 7\n9, 4, 1, 5\n10, 4, 5, 8\n") !=
        std::string::npos);
  auto face_lines = [](const std::string& text) {
    size_t n = 0;
    for (size_t at = 0; (at = text.find(", S", at)) != std::string::npos; ++at) ++n;
    return n;
  };
  CHECK(face_lines(inp) == cube.num_tris() - 4);
  write_mesh(dir.file("h.inp"), hexes);
  const std::string hinp = slurp(dir.file("h.inp"));
  CHECK(hinp.find("*ELEMENT, TYPE=C3D8, ELSET=REGION5\n2, 2, 3, 6, 5, 8, 9, 12, 11\n") != std::string::npos);
  CHECK(face_lines(hinp) == hexes.num_quads());
  CHECK(hinp.find("TYPE=S4") == std::string::npos);
  // A surface mesh has no volume element to hang its faces on: they stay S3 elements.
  Mesh shell = cube;
  shell.tets.clear();
  shell.tet_region.clear();
  write_mesh(dir.file("s.inp"), shell);
  const std::string sinp = slurp(dir.file("s.inp"));
  CHECK(sinp.find("*ELEMENT, TYPE=S3, ELSET=ISO1\n") != std::string::npos);
  CHECK(sinp.find("*SURFACE") == std::string::npos);
  // A surface format needs faces.
  Mesh bare = cube;
  bare.tris.clear();
  bare.tri_tag.clear();
  CHECK_THROWS_AS(write_mesh(dir.file("bare.off"), bare), Error);
  CHECK_FALSE(fs::exists(dir.file("bare.off")));
}

TEST_CASE("xdmf: one volume element type, three grids over one .h5, nothing else left", "[io][mesh]") {
  TempDir dir;
  write_mesh(dir.file("t.xdmf"), tet_cube());
  const std::string x = slurp(dir.file("t.xdmf"));
  CHECK(x.find("<Grid Name=\"mesh\"") != std::string::npos);
  CHECK(x.find("<Grid Name=\"region\"") != std::string::npos);
  CHECK(x.find("<Grid Name=\"tag\"") != std::string::npos);
  CHECK(x.find("TopologyType=\"Tetrahedron\" NumberOfElements=\"6\" NodesPerElement=\"4\"") != std::string::npos);
  CHECK(x.find("TopologyType=\"Triangle\" NumberOfElements=\"12\"") != std::string::npos);
  CHECK(x.find(">t.h5:/tag/values<") != std::string::npos);  // relative to the .xdmf
  CHECK(fs::file_size(dir.file("t.h5")) > 8 * 3 * 8);
  // Reproducible: no object header records a time (HDF5 stamps creation and modification times,
  // as 32-bit seconds, unless told not to), so a second write gives the same bytes.
  const std::string h5 = slurp(dir.file("t.h5"));
  const auto now = uint32_t(std::time(nullptr));
  for (size_t i = 0; i + 4 <= h5.size(); ++i) {
    uint32_t v;
    std::memcpy(&v, h5.data() + i, 4);
    if (v + 600 >= now && v <= now + 600) FAIL("t.h5 holds a time stamp at byte " << i);
  }
  write_mesh(dir.file("t.xdmf"), tet_cube());
  CHECK(slurp(dir.file("t.h5")) == h5);
  write_mesh(dir.file("h.xdmf"), hex_pair());
  CHECK(slurp(dir.file("h.xdmf")).find("TopologyType=\"Hexahedron\"") != std::string::npos);
  CHECK(slurp(dir.file("h.xdmf")).find("TopologyType=\"Quadrilateral\"") != std::string::npos);
  Mesh shell = tet_cube();
  shell.tets.clear();
  shell.tet_region.clear();
  CHECK_THROWS_AS(write_mesh(dir.file("s.xdmf"), shell), Error);
  CHECK(dir.count() == 4);  // t.xdmf t.h5 h.xdmf h.h5: no temporaries, nothing for the refused mesh
}

TEST_CASE("a failed write leaves no file; a rewrite replaces the old file", "[io][mesh]") {
  TempDir dir;
  const std::string missing = dir.file("no_such_folder/out.vtu");
  try {
    write_mesh(missing, tet_cube());
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK((e.kind() == ErrorKind::resource || e.kind() == ErrorKind::input));
    CHECK(std::string(e.what()).find("out.vtu") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(missing));
  for (const char* ext : {".vtu", ".msh", ".mesh", ".inp", ".xdmf", ".off", ".stl", ".ply", ".obj"})
    CHECK_THROWS_AS(write_mesh(dir.file(std::string("no_such_folder/x") + ext), tet_cube()), Error);
  CHECK_THROWS_AS(write_mesh(dir.file("x.unknown"), tet_cube()), Error);

  const std::string p = dir.file("over.msh");
  write_mesh(p, tet_cube());
  write_mesh(p, hex_pair());
  require_same_mesh(hex_pair(), read_mesh(p));
  CHECK(dir.count() == 1);  // no temporaries left behind
}

TEST_CASE("readers turn bad vertex references into input Errors naming the element", "[io][mesh]") {
  TempDir dir;
  const std::string p = dir.file("bad.mesh");
  spit(p,
       "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
       "Tetrahedra\n2\n1 2 3 4 1\n1 2 3 9 1\nEnd\n");
  try {
    (void)read_mesh(p);
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::input);
    CHECK_THAT(e.what(), Catch::Contains(p + ": element 2 refers to vertex 9, but there are only 4 vertices"));
  }
  // Elements before vertices are checked once the vertices are known.
  spit(p, "MeshVersionFormatted 2\nDimension 3\nTriangles\n1\n1 2 5 3\nVertices\n3\n0 0 0 0\n1 0 0 0\n0 1 0 0\nEnd\n");
  CHECK_THROWS_WITH(read_mesh(p), Catch::Contains("element 1 refers to vertex 5, but there are only 3 vertices"));

  const std::string q = dir.file("bad.msh");
  write_mesh(q, tet_cube());
  std::string s = slurp(q);
  const size_t at = s.find("\n1 1 2 3 7\n");  // first tet (tag 1, nodes 1 2 3 7)
  REQUIRE(at != std::string::npos);
  s.replace(at, 11, "\n1 1 2 3 99\n");
  spit(q, s);
  CHECK_THROWS_WITH(read_mesh(q), Catch::Contains("element 1 refers to vertex 99, but there are only 8 vertices"));
}

TEST_CASE("huge counts in a small file are input Errors, not allocations", "[io][mesh]") {
  TempDir dir;
  const std::string p = dir.file("huge.mesh");
  spit(p, "MeshVersionFormatted 2\nDimension 3\nVertices\n999999999999999\n0 0 0 0\n");
  CHECK(read_fails_cleanly(p));
  spit(p, "MeshVersionFormatted 2\nDimension 3\nVertices\n-5\n");
  CHECK(read_fails_cleanly(p));
  const std::string q = dir.file("huge.msh");
  spit(q, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 99999999999 1 99999999999\n3 1 0 99999999999\n1\n");
  CHECK(read_fails_cleanly(q));
  const std::string v = dir.file("huge.vtu");
  spit(v,
       "<VTKFile type=\"UnstructuredGrid\" header_type=\"UInt64\"><UnstructuredGrid><Piece NumberOfPoints=\"1\" "
       "NumberOfCells=\"0\"><Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" "
       "offset=\"0\"/></Points></Piece></UnstructuredGrid><AppendedData encoding=\"raw\">_\xff\xff\xff\xff\xff\xff"
       "\xff\x7f</AppendedData></VTKFile>");
  CHECK(read_fails_cleanly(v));
}

TEST_CASE("truncated and corrupted files give input Errors, never crashes", "[io][mesh]") {
  TempDir dir;
  std::mt19937 rng(12345);
  for (const std::string ext : {".vtu", ".b64.vtu", ".msh", ".mesh"}) {
    INFO(ext);
    const std::string good = dir.file("good" + ext);
    MeshWriteOptions o;
    o.vtu_base64 = ext == ".b64.vtu";
    write_mesh(good, hex_pair(), o);
    const std::string data = slurp(good);
    const std::string p = dir.file("bad" + ext);
    // Truncations: an empty file and the first half always fail; every other length must not crash.
    spit(p, "");
    CHECK(read_fails_cleanly(p));
    spit(p, data.substr(0, data.size() / 2));
    CHECK(read_fails_cleanly(p));
    for (size_t n = 0; n < data.size(); n += 1 + data.size() / 97) {
      spit(p, data.substr(0, n));
      (void)read_fails_cleanly(p);
    }
    // Random byte corruption.
    for (int trial = 0; trial < 200; ++trial) {
      std::string d = data;
      const int flips = 1 + int(rng() % 4);
      for (int f = 0; f < flips; ++f) d[rng() % d.size()] = char(rng() % 256);
      spit(p, d);
      (void)read_fails_cleanly(p);
    }
    // Plain garbage.
    std::string g(2000, '\0');
    for (auto& ch : g) ch = char(rng() % 256);
    spit(p, g);
    CHECK(read_fails_cleanly(p));
  }
  CHECK_THROWS_AS(read_mesh(dir.file("does_not_exist.vtu")), Error);
  CHECK_THROWS_AS(read_mesh(dir.file("x.stl")), Error);
}

namespace {

// A VTU in another writer's dialect: UInt32 headers, zlib-compressed base64 binary points,
// ascii cells, appended base64 cell data.
std::string foreign_vtu(const Mesh& m) {
  auto compressed_b64 = [](const void* data, size_t n) {
    uLongf cap = compressBound(uLong(n));
    std::string comp(cap, '\0');
    REQUIRE(compress(reinterpret_cast<Bytef*>(comp.data()), &cap, static_cast<const Bytef*>(data), uLong(n)) == Z_OK);
    comp.resize(cap);
    const uint32_t header[4] = {1, uint32_t(n), uint32_t(n), uint32_t(comp.size())};
    std::string out;
    base64_encode_append(out, header, sizeof header);
    base64_encode_append(out, comp.data(), comp.size());
    return out;
  };
  std::vector<double> xyz;
  for (size_t i = 0; i < m.num_vertices(); ++i) xyz.insert(xyz.end(), {m.x[i], m.y[i], m.z[i]});
  std::ostringstream s;
  s.precision(17);
  const size_t nc = m.num_tets() + m.num_tris();
  s << "<?xml version=\"1.0\"?>\n<!-- a comment -->\n<VTKFile type='UnstructuredGrid' version='0.1' "
       "byte_order='LittleEndian' header_type='UInt32' compressor='vtkZLibDataCompressor'>\n<UnstructuredGrid>\n"
    << "<Piece NumberOfPoints=\"" << m.num_vertices() << "\" NumberOfCells=\"" << nc << "\">\n"
    << "<PointData></PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">\n"
    << compressed_b64(xyz.data(), xyz.size() * 8) << "\n</DataArray>\n</Points>\n<Cells>\n"
    << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (auto v : m.tets) s << v << " ";
  for (auto v : m.tris) s << v << " ";
  s << "\n</DataArray>\n<DataArray type=\"UInt32\" Name=\"offsets\" format=\"ascii\">";
  size_t off = 0;
  for (size_t i = 0; i < m.num_tets(); ++i) s << (off += 4) << " ";
  for (size_t i = 0; i < m.num_tris(); ++i) s << (off += 3) << " ";
  s << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">";
  for (size_t i = 0; i < m.num_tets(); ++i) s << "10 ";
  for (size_t i = 0; i < m.num_tris(); ++i) s << "5 ";
  s << "</DataArray>\n</Cells>\n<CellData>\n"
    << "<DataArray type=\"Int16\" Name=\"tag\" format=\"appended\" offset=\"0\"/>\n"
    << "<DataArray type=\"Int32\" Name=\"region\" format=\"appended\" offset=\"";
  std::vector<int16_t> tags;
  std::vector<int32_t> regions;
  for (size_t i = 0; i < m.num_tets(); ++i) tags.push_back(0), regions.push_back(m.tet_region[i]);
  for (size_t i = 0; i < m.num_tris(); ++i) tags.push_back(int16_t(m.tri_tag[i])), regions.push_back(0);
  // Appended base64, uncompressed payloads... but the file says zlib, so compress them too.
  const std::string a1 = compressed_b64(tags.data(), tags.size() * 2);
  const std::string a2 = compressed_b64(regions.data(), regions.size() * 4);
  s << a1.size() << "\"/>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"base64\">\n_"
    << a1 << a2 << "\n</AppendedData>\n</VTKFile>\n";
  return s.str();
}

}  // namespace

TEST_CASE("vtu reader accepts ascii, UInt32 headers, zlib and appended base64", "[io][mesh]") {
  TempDir dir;
  const Mesh m = tet_cube();
  const std::string p = dir.file("foreign.vtu");
  spit(p, foreign_vtu(m));
  require_same_mesh(m, read_mesh(p));
}

TEST_CASE("base64 decodes separately padded segments", "[io][mesh]") {
  std::vector<uint8_t> out;
  REQUIRE(base64_decode("AQ== AgM=\nBAUG", out));
  CHECK(out == std::vector<uint8_t>{1, 2, 3, 4, 5, 6});
  CHECK_FALSE(base64_decode("A", out));
  CHECK_FALSE(base64_decode("AB*D", out));
  std::string enc;
  base64_encode_append(enc, "hello", 5);
  CHECK(enc == "aGVsbG8=");
}

TEST_CASE("msh reader handles Gmsh's own layout", "[io][mesh]") {
  // Several node blocks with sparse tags and parametric coordinates, point and line elements to be
  // skipped, an entity without a physical group, an unknown section, elements out of tag order.
  TempDir dir;
  const std::string p = dir.file("gmsh.msh");
  spit(p,
       "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Comments\nanything $Nodes here\n$EndComments\n"
       "$PhysicalNames\n2\n2 7 \"outer\"\n3 9 \"solid\"\n$EndPhysicalNames\n"
       "$Entities\n1 1 2 1\n"
       "5 0 0 0 0\n"
       "1 0 0 0 1 0 0 0 2 5 -5\n"
       "1 0 0 0 1 1 0 1 7 3 1 2 3\n"
       "2 0 0 0 1 0 1 0 0\n"
       "1 0 0 0 1 1 1 1 9 1 1\n"
       "$EndEntities\n"
       "$Nodes\n3 4 10 40\n"
       "0 5 0 1\n10\n0 0 0\n"
       "2 1 1 2\n20\n30\n1 0 0 0.5 0.25\n0 1 0 0 1\n"
       "3 1 0 1\n40\n0 0 1\n"
       "$EndNodes\n"
       "$Elements\n4 5 1 9\n"
       "0 5 15 1\n9 10\n"
       "1 1 1 1\n8 10 20\n"
       "2 1 2 1\n5 10 30 20\n"
       "3 1 4 2\n3 10 20 30 40\n1 10 30 40 20\n"
       "$EndElements\n$NodeData\n1\n\"x\"\n$EndNodeData\n");
  const Mesh m = read_mesh(p);
  REQUIRE(m.num_vertices() == 4);
  CHECK(m.x == std::vector<double>{0, 1, 0, 0});
  CHECK(m.z == std::vector<double>{0, 0, 0, 1});
  CHECK(m.tets == std::vector<uint32_t>{0, 2, 3, 1, 0, 1, 2, 3});  // tag 1 before tag 3
  CHECK(m.tet_region == std::vector<int32_t>{9, 9});               // physical tag: "solid" is no ivmesh name
  CHECK(m.tris == std::vector<uint32_t>{0, 2, 1});
  CHECK(m.tri_tag == std::vector<int32_t>{3});                     // "outer" decodes to tag 3
  // Rejected: other versions, binary, a node tag that no node has.
  spit(p, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
  CHECK_THROWS_WITH(read_mesh(p), Catch::Contains("only 4.1"));
  spit(p, "$MeshFormat\n4.1 1 8\n$EndMeshFormat\n");
  CHECK_THROWS_WITH(read_mesh(p), Catch::Contains("binary"));
  spit(p,
       "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1 1 1\n3 1 0 1\n1\n0 0 0\n$EndNodes\n"
       "$Elements\n1 1 1 1\n2 1 2 1\n1 1 1 2\n$EndElements\n");
  CHECK_THROWS_WITH(read_mesh(p), Catch::Contains("element 1 refers to vertex 2, but there are only 1 vertices"));
}

TEST_CASE("labels mode: the label pairs round trip through vtu, msh and medit", "[io][mesh][labels]") {
  TempDir dir;
  const Mesh m = label_mesh::eight_voxels();
  REQUIRE(m.has_label_pairs());
  for (const std::string ext : {".vtu", ".b64.vtu", ".msh", ".mesh"}) {
    INFO(ext);
    const std::string p = dir.file(std::string("l") + ext);
    MeshWriteOptions o;
    o.vtu_base64 = ext == ".b64.vtu";
    write_mesh(p, m, o);
    const Mesh back = read_mesh(p);
    require_same_mesh(m, back);
    CHECK(back.tri_labels == m.tri_labels);
    // What `ivmesh check` sees in the file: eight closed regions, the stored interfaces match.
    const auto r = check_mesh(back);
    CHECK(r["valid"] == true);
    CHECK(r["regions"].size() == 8);
    CHECK(r["interface_check"]["stored_faces_match"] == true);
    const std::string first = slurp(p);
    write_mesh(p, m, o);
    CHECK(slurp(p) == first);
  }
}

TEST_CASE("labels mode: writers name the label and interface groups", "[io][mesh][labels]") {
  TempDir dir;
  const Mesh m = label_mesh::eight_voxels();
  std::map<std::pair<int, int>, int> number;  // pair -> interface number, and its face count
  std::map<std::pair<int, int>, size_t> faces;
  for (size_t t = 0; t < m.num_tris(); ++t) {
    const std::pair<int, int> p{m.tri_labels[2 * t], m.tri_labels[2 * t + 1]};
    number[p] = m.tri_tag[t];
    ++faces[p];
  }
  REQUIRE(number.size() == 20);
  auto name = [](const std::pair<int, int>& p) {
    return "interface_" + std::to_string(p.first) + "_" + std::to_string(p.second);
  };
  // Gmsh: 3D label_N with physical tag N, 2D interface_A_B with the interface number.
  write_mesh(dir.file("l.msh"), m);
  const std::string msh = slurp(dir.file("l.msh"));
  for (int l = 1; l <= 8; ++l)
    CHECK(msh.find("\n3 " + std::to_string(l) + " \"label_" + std::to_string(l) + "\"\n") != std::string::npos);
  for (const auto& [p, n] : number)
    CHECK(msh.find("\n2 " + std::to_string(n) + " \"" + name(p) + "\"\n") != std::string::npos);
  CHECK(msh.find("region_") == std::string::npos);
  // VTU: the pair as two cell arrays.
  write_mesh(dir.file("l.vtu"), m);
  const std::string vtu = slurp(dir.file("l.vtu"));
  CHECK(vtu.find("Name=\"label_a\"") != std::string::npos);
  CHECK(vtu.find("Name=\"label_b\"") != std::string::npos);
  // MEDIT: the numbers' pairs in comments.
  write_mesh(dir.file("l.mesh"), m);
  const std::string medit = slurp(dir.file("l.mesh"));
  for (const auto& [p, n] : number)
    CHECK(medit.find("# ivmesh interface " + std::to_string(n) + " labels " + std::to_string(p.first) + " " +
                     std::to_string(p.second) + "\n") != std::string::npos);
  // Abaqus: ELSET=label_N; one element surface per pair on the faces of A's tets (B's when A is 0).
  write_mesh(dir.file("l.inp"), m);
  const std::string inp = slurp(dir.file("l.inp"));
  for (int l = 1; l <= 8; ++l)
    CHECK(inp.find("*ELEMENT, TYPE=C3D4, ELSET=label_" + std::to_string(l) + "\n") != std::string::npos);
  CHECK(inp.find("TYPE=S3") == std::string::npos);
  for (const auto& [p, n] : faces) {
    INFO(name(p));
    const std::string head = "*SURFACE, TYPE=ELEMENT, NAME=" + name(p) + "\n";
    size_t at = inp.find(head);
    REQUIRE(at != std::string::npos);
    at += head.size();
    size_t lines = 0;
    while (at < inp.size() && inp[at] != '*') {
      const size_t eol = inp.find('\n', at);
      const long element = std::stol(inp.substr(at, eol - at));
      CHECK(m.tet_region[size_t(element - 1)] == (p.first != 0 ? p.first : p.second));
      ++lines;
      at = eol + 1;
    }
    CHECK(lines == n);
  }
}

TEST_CASE("ordinary meshes get none of the labels-mode additions", "[io][mesh][labels]") {
  TempDir dir;
  for (const auto& c : kCases) {
    const Mesh m = c.make();
    for (const std::string ext : {".vtu", ".msh", ".mesh", ".inp"}) {
      INFO(c.name << " " << ext);
      const std::string p = dir.file(std::string("o") + ext);
      MeshWriteOptions o;
      o.vtu_compress = false;
      write_mesh(p, m, o);
      const std::string s = slurp(p);
      for (const char* mark : {"label_", "interface_", "# ivmesh"}) CHECK(s.find(mark) == std::string::npos);
      if (ext != ".inp") CHECK(!read_mesh(p).has_label_pairs());
    }
  }
}

TEST_CASE("labels mode: malformed label pairs are refused before any file exists", "[io][mesh][labels]") {
  TempDir dir;
  const Mesh good = label_mesh::eight_voxels();
  Mesh short_pairs = good, unordered = good, renumbered = good;
  short_pairs.tri_labels.pop_back();
  std::swap(unordered.tri_labels[0], unordered.tri_labels[1]);
  renumbered.tri_tag[0] = renumbered.tri_tag.back();  // one number for two pairs
  for (const Mesh* m : {&short_pairs, &unordered, &renumbered}) {
    CHECK_THROWS_AS(write_mesh(dir.file("bad.msh"), *m), Error);
    CHECK_FALSE(fs::exists(dir.file("bad.msh")));
  }
}
