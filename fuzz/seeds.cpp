// ivmesh_fuzz_seeds OUTDIR: writes the seed corpora of the fuzz targets, OUTDIR/<target>/*, where
// <target> is the fuzz_<target>.cpp name (nrrd nhdr mha mhd nifti raw vtu msh medit). Seeds come
// from the project's own writers (write_nrrd, write_mesh on a small mesher output) plus hand-written
// headers for the formats ivmesh only reads. Deterministic; small (a few KB each).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <type_traits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "extract/mesher.hpp"
#include "io/gzip.hpp"
#include "io/mesh_writer.hpp"
#include "io/volume_writer.hpp"
#include "synth/analytic.hpp"
#include "synth/noise.hpp"

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

namespace {

std::string out_dir;

void save(const std::string& target, const std::string& name, const Bytes& b) {
  fs::create_directories(out_dir + "/" + target);
  std::ofstream f(out_dir + "/" + target + "/" + name, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}
Bytes bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }
Bytes slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
Bytes cat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
// Samples of a small volume in a given type and byte order.
template <class T>
Bytes samples(const ivmesh::Volume& v, bool big, double scale) {
  Bytes out;
  for (float f : v.data) {
    double d = double(f) * scale;  // clamp into T's range: out-of-range float->int conversion is UB
    if constexpr (std::is_integral_v<T>)
      d = std::clamp(d, double(std::numeric_limits<T>::min()), double(std::numeric_limits<T>::max()));
    T t = T(d);
    uint8_t b[sizeof(T)];
    std::memcpy(b, &t, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    out.insert(out.end(), b, b + sizeof(T));
  }
  return out;
}
Bytes detached(const std::string& header, const Bytes& data) {
  Bytes b = bytes(header);
  b.push_back(0xFF);  // fuzz_util.hpp kSplitMarker
  return cat(b, data);
}

void nrrd_seeds(const ivmesh::Volume& v) {
  const std::string tmp = out_dir + "/.tmp.nrrd";
  ivmesh::write_nrrd(tmp, v, false);
  save("nrrd", "float_raw.nrrd", slurp(tmp));
  ivmesh::write_nrrd(tmp, v, true);
  save("nrrd", "float_gzip.nrrd", slurp(tmp));
  fs::remove(tmp);
  const Bytes u16 = samples<uint16_t>(v, true, 1000);
  save("nrrd", "ushort_big_dirs.nrrd",
       cat(bytes("NRRD0004\n# comment\ntype: unsigned short\ndimension: 3\nsizes: 5 4 3\nendian: big\n"
                 "space: left-posterior-superior\nspace directions: (0,1.5,0) (2,0,0) (0,0,-1)\n"
                 "space origin: (1,2,3)\nkinds: domain domain domain\nencoding: raw\nkey:=value\n\n"),
           u16));
  save("nrrd", "uchar_skip.nrrd",
       cat(bytes("NRRD0001\ntype: uchar\ndimension: 3\nsizes: 5 4 3\nspacings: 1 1 2\nbyte skip: -1\n"
                 "encoding: raw\n\n"),
           samples<uint8_t>(v, false, 100)));
  const Bytes f64 = samples<double>(v, false, 1);
  save("nhdr", "double.nhdr",
       detached("NRRD0004\ntype: double\ndimension: 3\nsizes: 5 4 3\nencoding: raw\ndata file: data.raw\n", f64));
  save("nhdr", "short_gzip_lineskip.nhdr",
       detached("NRRD0005\ntype: short\ndimension: 3\nsizes: 5 4 3\nendian: little\nencoding: gzip\n"
                "spacings: 0.5 0.5 1\ndata file: ./data.raw\n",
                ivmesh::deflate_bytes(samples<int16_t>(v, false, 300).data(), v.size() * 2, ivmesh::ZFormat::gzip)));
  save("nhdr", "int_lineskip.nhdr",
       detached("NRRD0004\ntype: int\ndimension: 3\nsizes: 5 4 3\nline skip: 1\nbyte skip: 2\nencoding: raw\n"
                "data file: data.raw\n",
                cat(bytes("text line\nxx"), samples<int32_t>(v, false, 1e4))));
}

void metaimage_seeds(const ivmesh::Volume& v) {
  const std::string common = "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\n";
  const Bytes f32 = samples<float>(v, false, 1);
  save("mha", "float.mha",
       cat(bytes(common + "ElementSpacing = 1 2 0.5\nOffset = 1 2 3\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n"
                          "ElementType = MET_FLOAT\nElementDataFile = LOCAL\n"),
           f32));
  const Bytes z = ivmesh::deflate_bytes(samples<int16_t>(v, true, 300).data(), v.size() * 2, ivmesh::ZFormat::zlib);
  save("mha", "short_msb_zlib.mha",
       cat(bytes(common + "BinaryDataByteOrderMSB = True\nCompressedData = True\nCompressedDataSize = " +
                 std::to_string(z.size()) + "\nAnatomicalOrientation = RAI\nElementType = MET_SHORT\n"
                                            "ElementDataFile = LOCAL\n"),
           z));
  save("mhd", "uchar.mhd",
       detached(common + "ElementSize = 1 1 1\nElementType = MET_UCHAR\nElementDataFile = data.raw\n",
                samples<uint8_t>(v, false, 100)));
  save("mhd", "double_header.mhd",
       detached(common + "HeaderSize = 3\nPosition = 0 0 0\nRotation = 0 1 0 1 0 0 0 0 1\n"
                         "ElementType = MET_DOUBLE\nElementDataFile = data.raw\n",
                cat(bytes("abc"), samples<double>(v, false, 1))));
  save("mhd", "uint_zlib.mhd",
       detached(common + "CompressedData = True\nElementByteOrderMSB = False\nElementType = MET_UINT\n"
                         "ElementDataFile = data.raw\n",
                ivmesh::deflate_bytes(samples<uint32_t>(v, false, 1000).data(), v.size() * 4, ivmesh::ZFormat::zlib)));
}

// A NIfTI-1 single file: 348-byte header, 4-byte extension flag, samples at vox_offset 352.
Bytes nifti(const ivmesh::Volume& v, int16_t datatype, int16_t bitpix, const Bytes& data, bool sform, bool qform) {
  Bytes h(352, 0);
  auto i32 = [&](size_t at, int32_t x) { std::memcpy(&h[at], &x, 4); };
  auto i16 = [&](size_t at, int16_t x) { std::memcpy(&h[at], &x, 2); };
  auto f32 = [&](size_t at, float x) { std::memcpy(&h[at], &x, 4); };
  i32(0, 348);
  i16(40, 3);
  for (int a = 0; a < 3; ++a) i16(42 + 2 * a, int16_t(v.dims[a]));
  i16(48, 1);
  i16(70, datatype);
  i16(72, bitpix);
  f32(76, -1);  // qfac
  f32(80, 1.5f), f32(84, 2), f32(88, 0.5f);
  f32(108, 352);
  f32(112, 2), f32(116, 1);  // scl_slope, scl_inter
  if (qform) {
    i16(252, 1);
    f32(256, 0), f32(260, 0), f32(264, 0.7071f);
    f32(268, 1), f32(272, 2), f32(276, 3);
  }
  if (sform) {
    i16(254, 2);
    f32(280, 1.5f), f32(296 + 4, 2), f32(312 + 8, 0.5f);
    f32(292, 10), f32(308, 20), f32(324, 30);
  }
  std::memcpy(&h[344], "n+1\0", 4);
  return cat(h, data);
}

void nifti_seeds(const ivmesh::Volume& v) {
  // Byte 0 selects the container in fuzz_nifti: 0 .nii, 1 .nii.gz as is, 2 compressed by the target.
  const Bytes a = nifti(v, 16, 32, samples<float>(v, false, 1), true, false);
  const Bytes b = nifti(v, 4, 16, samples<int16_t>(v, false, 300), false, true);
  const Bytes c = nifti(v, 2, 8, samples<uint8_t>(v, false, 100), false, false);
  save("nifti", "float_sform.nii", cat({0}, a));
  save("nifti", "short_qform.nii", cat({0}, b));
  save("nifti", "uchar_pixdim.nii", cat({0}, c));
  save("nifti", "float_sform.nii.gz", cat({1}, ivmesh::deflate_bytes(a.data(), a.size(), ivmesh::ZFormat::gzip)));
  save("nifti", "short_qform_gz_here", cat({2}, b));
  // Big-endian header: swap the fields written above (sizeof_hdr and dim only, enough to parse).
  Bytes be = nifti(v, 2, 8, samples<uint8_t>(v, false, 100), false, false);
  auto swap = [&](size_t at, size_t n) { std::reverse(be.begin() + long(at), be.begin() + long(at + n)); };
  swap(0, 4);
  for (int k = 0; k < 8; ++k) swap(40 + 2 * k, 2);
  swap(70, 2), swap(72, 2);
  for (int k = 0; k < 8; ++k) swap(76 + 4 * k, 4);
  swap(108, 4), swap(112, 4), swap(116, 4);
  save("nifti", "uchar_bigendian.nii", cat({0}, be));
}

void raw_seeds(const ivmesh::Volume& v) {
  // fuzz_raw options: type, flags (bit0 big, bits1-2 container), dims-1 x3, header bytes (2), spacing.
  auto opts = [](uint8_t type, uint8_t flags, uint16_t header) {
    return Bytes{type, flags, 4, 3, 2, uint8_t(header & 0xff), uint8_t(header >> 8), 16};
  };
  save("raw", "uint8", cat(opts(0, 0, 0), samples<uint8_t>(v, false, 100)));
  save("raw", "int16_big_header", cat(opts(3, 1, 16), cat(Bytes(16, 7), samples<int16_t>(v, true, 300))));
  save("raw", "float_gz_here", cat(opts(6, 4, 0), samples<float>(v, false, 1)));
  const Bytes d = samples<double>(v, false, 1);
  save("raw", "double_gz", cat(opts(7, 2, 0), ivmesh::deflate_bytes(d.data(), d.size(), ivmesh::ZFormat::gzip)));
  save("raw", "uint32_forced", cat(opts(4, 6, 4), cat(Bytes(4, 0), samples<uint32_t>(v, false, 1000))));
}

void mesh_seeds() {
  const auto sphere = ivmesh::make_sphere(11, 3.0);
  ivmesh::MeshParams p;
  p.region.iso1 = sphere.iso;
  const std::string tmp = out_dir + "/.tmp";
  ivmesh::MeshWriteOptions base64;
  base64.vtu_base64 = true;
  for (auto e : {ivmesh::ElementType::tet, ivmesh::ElementType::hex}) {
    p.element = e;
    const ivmesh::Mesh m = ivmesh::mesh_volume(sphere.volume, p).mesh;
    const std::string n = ivmesh::to_string(e);
    ivmesh::write_mesh(tmp + ".vtu", m);
    save("vtu", n + "_appended.vtu", slurp(tmp + ".vtu"));
    ivmesh::write_mesh(tmp + ".vtu", m, base64);
    save("vtu", n + "_base64.vtu", slurp(tmp + ".vtu"));
    ivmesh::write_mesh(tmp + ".msh", m);
    save("msh", n + ".msh", slurp(tmp + ".msh"));
    ivmesh::write_mesh(tmp + ".mesh", m);
    save("medit", n + ".mesh", slurp(tmp + ".mesh"));
    for (const char* x : {".vtu", ".msh", ".mesh"}) fs::remove(tmp + x);
  }
  save("vtu", "ascii_zlib_hint.vtu",
       bytes("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
             "header_type=\"UInt32\">\n<UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">\n"
             "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0 0 0 1"
             "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2 3"
             "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">4</DataArray>\n"
             "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10</DataArray></Cells>\n"
             "<CellData><DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">1</DataArray></CellData>\n"
             "</Piece></UnstructuredGrid></VTKFile>\n"));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: ivmesh_fuzz_seeds OUTDIR\n";
    return 2;
  }
  out_dir = argv[1];
  try {
    fs::create_directories(out_dir);
    ivmesh::Volume v = ivmesh::make_smoothed_noise(7, {5, 4, 3}, 1.0);
    v.spacing = {1, 2, 0.5};
    nrrd_seeds(v);
    metaimage_seeds(v);
    nifti_seeds(v);
    raw_seeds(v);
    mesh_seeds();
  } catch (const std::exception& e) {
    std::cerr << "ivmesh_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
