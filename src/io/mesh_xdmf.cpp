// XDMF 3 with its heavy data in HDF5 (FILE.xdmf and FILE.h5 beside it), laid out the way
// dolfinx.io.XDMFFile reads it (read_mesh / read_meshtags), so FEniCSx users need no conversion:
//   Grid "mesh":   Topology Tetrahedron (or Hexahedron, VTK vertex order), Geometry XYZ, and the
//                  cell Attribute "region" (for ParaView);
//   Grid "region": the same topology datasets with Attribute "region": read_meshtags(mesh, "region");
//   Grid "tag":    the boundary triangles (quads) with Attribute "tag": read_meshtags(mesh, "tag")
//                  once mesh.topology.create_connectivity(2, 3) exists.
// HDF5: /mesh/geometry (N x 3 float64), /mesh/topology (M x 4|8), /mesh/region (M), /tag/topology
// (F x 3|4), /tag/values (F); indices Int32 when they fit, else Int64; values Int32. Both files go
// through AtomicFile (the .h5 first, then the .xdmf that names it). No object records its times,
// so the same mesh gives a byte-identical .h5.
// Labels mode: the cell tags ("region") are the tets' labels and the facet tags ("tag") the
// triangles' interface numbers (Mesh::tri_tag: the label pairs' ranks in (A, B) order; the pairs
// themselves are in the .msh, .vtu and .mesh writers' output).
#include <hdf5.h>

#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/mesh_io_detail.hpp"

namespace ivmesh::detail {

namespace {

// An HDF5 handle closed on scope exit; any failure is a resource Error naming the file.
class H5 {
 public:
  H5(hid_t id, herr_t (*close)(hid_t), const std::string& path) : id_(id), close_(close) {
    if (id < 0) throw resource_error(path + ": HDF5 could not create the file or a dataset in it");
  }
  ~H5() { close_(id_); }
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t rc, const std::string& path) {
  if (rc < 0) throw resource_error(path + ": HDF5 write failed (disk full?)");
}

// An object creation property list that records no times: HDF5 stamps every object header with
// its creation and modification times by default, so the same mesh would give a different .h5 on
// every run.
hid_t untimed(hid_t plist, const std::string& path) {
  if (plist >= 0) check(H5Pset_obj_track_times(plist, 0), path);
  return plist;
}

void make_group(hid_t file, const char* name, const std::string& path) {
  H5 gcpl(untimed(H5Pcreate(H5P_GROUP_CREATE), path), H5Pclose, path);
  H5 group(H5Gcreate2(file, name, H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose, path);
}

// A rows x cols dataset (1-D when cols is 1) of file type `ftype` from `data` of memory type
// `mtype` (HDF5 converts, e.g. uint32 indices to Int32/Int64).
void write_dataset(hid_t file, const std::string& path, const char* name, hid_t ftype, hid_t mtype, const void* data,
                   hsize_t rows, hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  H5 space(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), H5Sclose, path);
  H5 dcpl(untimed(H5Pcreate(H5P_DATASET_CREATE), path), H5Pclose, path);
  H5 set(H5Dcreate2(file, name, ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose, path);
  if (rows > 0) check(H5Dwrite(set, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path);
}

// The N x 3 geometry from the three coordinate arrays, one column at a time (no interleaved copy).
void write_geometry(hid_t file, const std::string& path, const Mesh& m) {
  const hsize_t n = m.num_vertices(), dims[2] = {n, 3};
  H5 space(H5Screate_simple(2, dims, nullptr), H5Sclose, path);
  H5 dcpl(untimed(H5Pcreate(H5P_DATASET_CREATE), path), H5Pclose, path);
  H5 set(H5Dcreate2(file, "/mesh/geometry", H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose, path);
  if (n == 0) return;
  H5 mem(H5Screate_simple(1, &n, nullptr), H5Sclose, path);
  const std::vector<double>* cols[3] = {&m.x, &m.y, &m.z};
  for (hsize_t k = 0; k < 3; ++k) {
    const hsize_t start[2] = {0, k}, count[2] = {n, 1};
    check(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr), path);
    check(H5Dwrite(set, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, cols[k]->data()), path);
  }
}

std::string data_item(const std::string& h5name, const char* dataset, size_t rows, size_t cols, const char* type,
                      int precision) {
  std::string s = "<DataItem Dimensions=\"" + std::to_string(rows);
  if (cols > 1) s.append(" ").append(std::to_string(cols));
  s.append("\" NumberType=\"").append(type).append("\" Precision=\"").append(std::to_string(precision));
  return s.append("\" Format=\"HDF\">").append(h5name).append(":").append(dataset).append("</DataItem>");
}

// The mesh's one volume element type and its faces, with a region (tag) for each.
struct XdmfParts {
  bool tets;
  const std::vector<uint32_t>* cells;
  const std::vector<uint32_t>* faces;
  size_t per, fper, nc, nf;
  std::vector<int32_t> region, tag;
  bool wide;  // indices need Int64
};

XdmfParts parts_of(const std::string& path, const Mesh& mesh) {
  const bool tets = mesh.num_tets() > 0;
  if (tets == (mesh.num_hexes() > 0))
    throw input_error(path + ": XDMF holds one volume element type; this mesh has " +
                      std::string(tets ? "both tets and hexes" : "no volume elements (use a surface format)"));
  XdmfParts p{tets, tets ? &mesh.tets : &mesh.hexes, tets ? &mesh.tris : &mesh.quads, tets ? 4u : 8u, tets ? 3u : 4u,
              0, 0, tets ? mesh.tet_region : mesh.hex_region, tets ? mesh.tri_tag : mesh.quad_tag,
              mesh.num_vertices() > size_t(INT32_MAX)};
  p.nc = p.cells->size() / p.per;
  p.nf = p.faces->size() / p.fper;
  p.region.resize(p.nc, 0);
  p.tag.resize(p.nf, 0);
  return p;
}

void write_h5(const std::string& h5path, const std::string& temp, const Mesh& mesh, const XdmfParts& p) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become one-line Errors, not HDF5 stacks on stderr
  const hid_t itype = p.wide ? H5T_STD_I64LE : H5T_STD_I32LE;
  H5 file(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, h5path);
  make_group(file, "/mesh", h5path);
  make_group(file, "/tag", h5path);
  write_geometry(file, h5path, mesh);
  write_dataset(file, h5path, "/mesh/topology", itype, H5T_NATIVE_UINT32, p.cells->data(), p.nc, p.per);
  write_dataset(file, h5path, "/mesh/region", H5T_STD_I32LE, H5T_NATIVE_INT32, p.region.data(), p.nc, 1);
  write_dataset(file, h5path, "/tag/topology", itype, H5T_NATIVE_UINT32, p.faces->data(), p.nf, p.fper);
  write_dataset(file, h5path, "/tag/values", H5T_STD_I32LE, H5T_NATIVE_INT32, p.tag.data(), p.nf, 1);
  check(H5Fflush(file, H5F_SCOPE_GLOBAL), h5path);
}

std::string topology_xml(const std::string& h5name, const char* type, const char* dataset, size_t n, size_t per,
                         bool wide) {
  return "<Topology TopologyType=\"" + std::string(type) + "\" NumberOfElements=\"" + std::to_string(n) +
         "\" NodesPerElement=\"" + std::to_string(per) + "\">\n        " +
         data_item(h5name, dataset, n, per, "Int", wide ? 8 : 4) + "\n      </Topology>\n";
}

std::string attribute_xml(const std::string& h5name, const char* name, const char* dataset, size_t n) {
  return "<Attribute Name=\"" + std::string(name) + "\" AttributeType=\"Scalar\" Center=\"Cell\">\n        " +
         data_item(h5name, dataset, n, 1, "Int", 4) + "\n      </Attribute>\n";
}

}  // namespace

void write_xdmf(const std::string& path, const Mesh& mesh) {
  const XdmfParts p = parts_of(path, mesh);
  const std::string h5path = path.substr(0, path.find_last_of('.')) + ".h5";
  const std::string h5name = h5path.substr(h5path.find_last_of('/') + 1);  // the .xdmf names it relative
  {
    AtomicFile h5(h5path);
    write_h5(h5path, h5.temp_path(), mesh, p);
    h5.commit();
  }
  const std::string cells = topology_xml(h5name, p.tets ? "Tetrahedron" : "Hexahedron", "/mesh/topology", p.nc,
                                         p.per, p.wide);
  const std::string region = attribute_xml(h5name, "region", "/mesh/region", p.nc);
  const std::string geometry = "<xi:include xpointer=\"xpointer(/Xdmf/Domain/Grid[@Name='mesh']/Geometry)\"/>\n";
  AtomicFile file(path, false);
  OutBuf o(file.stream());
  o.put("<?xml version=\"1.0\"?>\n<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n  <Domain>\n");
  o.put("    <Grid Name=\"mesh\" GridType=\"Uniform\">\n      ").put(cells).put("      <Geometry GeometryType=\"XYZ\">\n");
  o.put("        ").put(data_item(h5name, "/mesh/geometry", mesh.num_vertices(), 3, "Float", 8));
  o.put("\n      </Geometry>\n      ").put(region).put("    </Grid>\n");
  o.put("    <Grid Name=\"region\" GridType=\"Uniform\">\n      ").put(geometry).put("      ").put(cells);
  o.put("      ").put(region).put("    </Grid>\n");
  o.put("    <Grid Name=\"tag\" GridType=\"Uniform\">\n      ").put(geometry).put("      ");
  o.put(topology_xml(h5name, p.tets ? "Triangle" : "Quadrilateral", "/tag/topology", p.nf, p.fper, p.wide));
  o.put("      ").put(attribute_xml(h5name, "tag", "/tag/values", p.nf)).put("    </Grid>\n  </Domain>\n</Xdmf>\n");
  o.flush();
  file.commit();
}

}  // namespace ivmesh::detail
