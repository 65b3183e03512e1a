// Volume readers and the NRRD writer: every format written by the test itself in every sample type
// and both byte orders (attached/detached, raw/compressed, non-trivial geometry), each bad input's
// Error kind and message, truncations and byte flips of valid files, and the real volumes in
// shared/data (skipped when missing).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "core/error.hpp"
#include "io/gzip.hpp"
#include "io/volume_reader.hpp"
#include "io/volume_writer.hpp"

using namespace ivmesh;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    std::random_device rd;
    path = fs::temp_directory_path() /
           ("ivmesh_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  fs::create_directories(fs::path(path).parent_path());
  std::error_code ec;
  fs::remove(path, ec);  // a fresh file: truncating one in place makes ext4 flush it on close (slow)
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}
void write_text(const std::string& path, const std::string& text) {
  write_bytes(path, std::vector<uint8_t>(text.begin(), text.end()));
}
std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
std::vector<uint8_t> concat(std::vector<uint8_t> a, const std::vector<uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
std::vector<uint8_t> bytes_of(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }

struct TypeCase {
  const char* name;     // ivmesh name
  size_t size;
  const char* nrrd;     // an NRRD alias
  const char* met;      // MetaImage ElementType
  int nifti;            // NIfTI datatype
};
const TypeCase kTypes[] = {
    {"uint8", 1, "uchar", "MET_UCHAR", 2},          {"int8", 1, "signed char", "MET_CHAR", 256},
    {"uint16", 2, "unsigned short", "MET_USHORT", 512}, {"int16", 2, "short", "MET_SHORT", 4},
    {"uint32", 4, "uint", "MET_UINT", 768},         {"int32", 4, "int", "MET_INT", 8},
    {"float32", 4, "float", "MET_FLOAT", 16},       {"float64", 8, "double", "MET_DOUBLE", 64}};

const std::array<int64_t, 3> kDims{3, 4, 5};
constexpr size_t kN = 60;

// Test values of a type, the extremes first; `expected` is what a reader must return (as float).
struct Samples {
  std::vector<uint8_t> le, be;
  std::vector<float> expected;
};

template <class T>
void put(Samples& s, T v) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  // host is little-endian on every machine this project targets; handle both anyway
  const bool host_le = [] { const uint16_t x = 1; uint8_t c; std::memcpy(&c, &x, 1); return c == 1; }();
  if (!host_le) std::reverse(b, b + sizeof(T));
  s.le.insert(s.le.end(), b, b + sizeof(T));
  std::reverse(b, b + sizeof(T));
  s.be.insert(s.be.end(), b, b + sizeof(T));
  s.expected.push_back(static_cast<float>(v));
}

template <class T>
Samples make_samples_t(size_t n) {
  Samples s;
  for (size_t i = 0; i < n; ++i) {
    T v;
    if constexpr (std::is_floating_point_v<T>) {
      v = i == 0 ? T(-3.0e30) : i == 1 ? T(2.5e30) : T((double(i) - 30.0) * 0.37 + 1e-3 * double(i * i));
    } else {
      const double lo = double(std::numeric_limits<T>::min()), hi = double(std::numeric_limits<T>::max());
      if (i == 0) v = std::numeric_limits<T>::min();
      else if (i == 1) v = std::numeric_limits<T>::max();
      else v = T(lo + std::fmod(double(i) * 7919.0 * (hi - lo) / 61.0, hi - lo));
    }
    put<T>(s, v);
  }
  return s;
}

Samples make_samples(const std::string& type, size_t n = kN) {
  if (type == "uint8") return make_samples_t<uint8_t>(n);
  if (type == "int8") return make_samples_t<int8_t>(n);
  if (type == "uint16") return make_samples_t<uint16_t>(n);
  if (type == "int16") return make_samples_t<int16_t>(n);
  if (type == "uint32") return make_samples_t<uint32_t>(n);
  if (type == "int32") return make_samples_t<int32_t>(n);
  if (type == "float32") return make_samples_t<float>(n);
  return make_samples_t<double>(n);
}

// A rotation about z by atan2(0.8, 0.6) (direction[r][c]: component r of axis c), non-unit spacing, an origin.
const Mat3 kDir{{{0.6, -0.8, 0.0}, {0.8, 0.6, 0.0}, {0.0, 0.0, 1.0}}};
const std::array<double, 3> kSpacing{0.5, 1.25, 2.0};
const std::array<double, 3> kOrigin{-10.5, 3.0, 7.25};

void check_geometry(const Volume& v, const std::array<double, 3>& spacing, const std::array<double, 3>& origin,
                    const Mat3& dir, double tol = 1e-9) {
  for (int a = 0; a < 3; ++a) {
    CHECK(v.spacing[a] == Approx(spacing[a]).margin(tol));
    CHECK(v.origin[a] == Approx(origin[a]).margin(tol));
    for (int r = 0; r < 3; ++r) CHECK(v.direction[r][a] == Approx(dir[r][a]).margin(tol));
  }
}

void check_values(const Volume& v, const std::vector<float>& expected) {
  REQUIRE(v.dims == kDims);
  REQUIRE(v.data.size() == expected.size());
  size_t bad = 0;
  for (size_t i = 0; i < expected.size(); ++i)
    if (std::memcmp(&v.data[i], &expected[i], 4) != 0) ++bad;
  CHECK(bad == 0);
}

std::string num(double d) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", d);
  return b;
}

// ---- NRRD ----
std::string nrrd_header(const TypeCase& t, bool big, bool gz, bool directions, const std::string& data_file = "") {
  std::string h = "NRRD0004\n# a comment\ntype: " + std::string(t.nrrd) + "\ndimension: 3\n";
  h += "sizes: 3 4 5\n";
  if (directions) {
    h += "space: left-posterior-superior\nspace directions:";
    for (int c = 0; c < 3; ++c)
      h += " (" + num(kDir[0][c] * kSpacing[c]) + ", " + num(kDir[1][c] * kSpacing[c]) + "," + num(kDir[2][c] * kSpacing[c]) + ")";
    h += "\nspace origin: (" + num(kOrigin[0]) + "," + num(kOrigin[1]) + "," + num(kOrigin[2]) + ")\n";
  } else {
    h += "spacings: 0.5 1.25 2\n";
  }
  h += "kinds: domain domain domain\nmy key:=some value\n";
  h += std::string("endian: ") + (big ? "big" : "little") + "\n";
  h += std::string("encoding: ") + (gz ? (big ? "gz" : "gzip") : "raw") + "\n";
  if (!data_file.empty()) h += "data file: " + data_file + "\n";
  return h;
}

// ---- MetaImage ----
std::string met_header(const TypeCase& t, bool big, bool compressed, const std::string& data_file,
                       size_t csize = 0) {  // csize 0: no CompressedDataSize line
  std::string h = "ObjectType = Image\nNDims = 3\nDimSize = 3 4 5\nElementType = " + std::string(t.met) + "\n";
  h += "ElementSpacing = 0.5 1.25 2\nOffset = " + num(kOrigin[0]) + " " + num(kOrigin[1]) + " " + num(kOrigin[2]) + "\n";
  h += "TransformMatrix =";
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {  // rows of the file's matrix are the axes
      h += ' ';
      h += num(kDir[r][c]);
    }
  h += "\nAnatomicalOrientation = RAI\n";
  h += std::string("BinaryDataByteOrderMSB = ") + (big ? "True" : "False") + "\n";
  h += std::string("CompressedData = ") + (compressed ? "True" : "False") + "\n";
  if (csize) h += "CompressedDataSize = " + std::to_string(csize) + "\n";
  h += "ElementDataFile = " + data_file + "\n";
  return h;
}

// ---- NIfTI-1 ----
enum class NiftiGeom { sform, qform, pixdim };
struct NiftiHeader {
  std::vector<uint8_t> b = std::vector<uint8_t>(352, 0);
  bool big;
  explicit NiftiHeader(bool big_endian) : big(big_endian) {}
  template <class T>
  void set(size_t off, T v) {
    uint8_t t[sizeof(T)];
    std::memcpy(t, &v, sizeof(T));
    if (big) std::reverse(t, t + sizeof(T));
    std::memcpy(b.data() + off, t, sizeof(T));
  }
};

std::vector<uint8_t> nifti_file(const TypeCase& t, bool big, NiftiGeom g, const std::vector<uint8_t>& data,
                                float slope = 0, float inter = 0, double qfac = 1) {
  NiftiHeader h(big);
  h.set<int32_t>(0, 348);
  h.set<int16_t>(40, 3);
  h.set<int16_t>(42, 3);
  h.set<int16_t>(44, 4);
  h.set<int16_t>(46, 5);
  for (int i = 4; i < 8; ++i) h.set<int16_t>(size_t(40 + 2 * i), 1);
  h.set<int16_t>(70, int16_t(t.nifti));
  h.set<int16_t>(72, int16_t(8 * t.size));
  h.set<float>(76, float(qfac));
  for (int a = 0; a < 3; ++a) h.set<float>(size_t(80 + 4 * a), float(kSpacing[a]));
  h.set<float>(108, 352.0f);
  h.set<float>(112, slope);
  h.set<float>(116, inter);
  if (g == NiftiGeom::sform) {
    h.set<int16_t>(254, 1);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) h.set<float>(size_t(280 + 16 * r + 4 * c), float(kDir[r][c] * kSpacing[c]));
      h.set<float>(size_t(280 + 16 * r + 12), float(kOrigin[r]));
    }
  } else if (g == NiftiGeom::qform) {
    h.set<int16_t>(252, 1);
    // rotation about z by theta with cos = 0.6: quaternion (cos(theta/2), 0, 0, sin(theta/2))
    const double theta = std::atan2(0.8, 0.6);
    h.set<float>(256, 0.0f);
    h.set<float>(260, 0.0f);
    h.set<float>(264, float(std::sin(theta / 2)));
    for (int r = 0; r < 3; ++r) h.set<float>(size_t(268 + 4 * r), float(kOrigin[r]));
  }
  std::memcpy(h.b.data() + 344, "n+1\0", 4);
  return concat(h.b, data);
}

std::string err_text(const std::function<void()>& f, ErrorKind* kind = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
  return "(no error)";
}

// Every bad input: one Error of the expected kind whose message names the file and the fault.
void require_error(const std::string& path, const std::string& fault, ErrorKind kind = ErrorKind::input,
                   const VolumeReadOptions& o = {}) {
  ErrorKind got = ErrorKind::internal;
  const std::string msg = err_text([&] { read_volume(path, o); }, &got);
  INFO("message: " << msg);
  CHECK(msg != "(no error)");
  CHECK(got == kind);
  CHECK_THAT(msg, Contains(path));
  CHECK_THAT(msg, Contains(fault));
}

}  // namespace

TEST_CASE("volume io: NRRD: every type, both endians, attached/detached, raw/gzip, both spacing forms", "[io][volume]") {
  TempDir dir;
  int files = 0;
  for (const auto& t : kTypes)
    for (bool big : {false, true})
      for (bool gz : {false, true})
        for (bool detached : {false, true})
          for (bool directions : {false, true}) {
            const Samples s = make_samples(t.name);
            const auto& data = big ? s.be : s.le;
            const std::vector<uint8_t> payload = gz ? deflate_bytes(data.data(), data.size(), ZFormat::gzip) : data;
            const std::string base = std::string(t.name) + (big ? "_be" : "_le") + (gz ? "_gz" : "_raw") +
                                     (directions ? "_dir" : "_sp");
            std::string path;
            if (detached) {
              path = dir.file("hdr/" + base + ".nhdr");
              const std::string rel = "data/" + base + (gz ? ".raw.gz" : ".raw");
              write_text(path, nrrd_header(t, big, gz, directions, rel));
              write_bytes(dir.file("hdr/" + rel), payload);
            } else {
              path = dir.file(base + ".nrrd");
              write_bytes(path, concat(bytes_of(nrrd_header(t, big, gz, directions) + "\n"), payload));
            }
            INFO(path);
            VolumeFileInfo info;
            const Volume v = read_volume(path, {}, &info);
            CHECK(v.sample_type == t.name);
            check_values(v, s.expected);
            if (directions) {
              check_geometry(v, kSpacing, kOrigin, kDir);
              CHECK(info.space == "left-posterior-superior");
            } else {
              check_geometry(v, kSpacing, {0, 0, 0}, identity3());
            }
            CHECK(info.format == "nrrd");
            CHECK(info.encoding == (gz ? "gzip" : "raw"));
            ++files;
          }
  CHECK(files == 128);
}

TEST_CASE("volume io: NRRD: type aliases, CRLF lines, byte skip, line skip, negative spacing", "[io][volume]") {
  TempDir dir;
  const std::pair<const char*, const char*> aliases[] = {
      {"unsigned char", "uint8"}, {"uint8_t", "uint8"}, {"int8_t", "int8"},  {"signed char", "int8"},
      {"short int", "int16"},    {"int16_t", "int16"}, {"ushort", "uint16"}, {"unsigned int", "uint32"},
      {"int32", "int32"},        {"float", "float32"}, {"double", "float64"}};
  for (const auto& [alias, canonical] : aliases) {
    const Samples s = make_samples(canonical);
    const std::string p = dir.file(std::string("alias_") + canonical + ".nrrd");
    write_bytes(p, concat(bytes_of("NRRD0005\r\ntype: " + std::string(alias) +
                                   "\r\ndimension: 3\r\nsizes: 3 4 5\r\nendian: little\r\nencoding: raw\r\n\r\n"),
                          s.le));
    INFO(alias);
    const Volume v = read_volume(p);
    CHECK(v.sample_type == canonical);
    check_values(v, s.expected);
  }
  // byte skip (raw: from the data start; -1: data at the end; gzip: decompressed bytes)
  const Samples s = make_samples("int16");
  const std::string junk = "0123456789";
  {
    const std::string p = dir.file("skip.nrrd");
    write_bytes(p, concat(bytes_of("NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 4 5\nbyte skip: 10\nencoding: raw\n\n" + junk), s.le));
    check_values(read_volume(p), s.expected);
  }
  {
    const std::string p = dir.file("skipend.nhdr");
    write_text(p, "NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 4 5\nbyte skip: -1\nencoding: raw\ndata file: skipend.dat\n");
    write_bytes(dir.file("skipend.dat"), concat(bytes_of(junk + junk), s.le));
    check_values(read_volume(p), s.expected);
  }
  {
    const std::string p = dir.file("skipgz.nrrd");
    const auto raw = concat(bytes_of(junk), s.le);
    write_bytes(p, concat(bytes_of("NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 4 5\nbyte skip: 10\nencoding: gzip\n\n"),
                          deflate_bytes(raw.data(), raw.size(), ZFormat::gzip)));
    check_values(read_volume(p), s.expected);
  }
  {
    const std::string p = dir.file("lines.nhdr");
    write_text(p, "NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 4 5\nline skip: 2\nencoding: raw\ndata file: lines.dat\n");
    write_bytes(dir.file("lines.dat"), concat(bytes_of("first line\nsecond\n"), s.le));
    check_values(read_volume(p), s.expected);
  }
  {
    const std::string p = dir.file("negspacing.nrrd");
    write_bytes(p, concat(bytes_of("NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 4 5\nspacings: -2 1 nan\nencoding: raw\n\n"), s.le));
    const Volume v = read_volume(p);
    CHECK(v.spacing == std::array<double, 3>{2, 1, 1});
    CHECK(v.direction[0][0] == -1);
  }
  {  // two gzip members back to back
    const std::string p = dir.file("members.nrrd");
    const auto a = deflate_bytes(s.le.data(), 50, ZFormat::gzip);
    const auto b = deflate_bytes(s.le.data() + 50, s.le.size() - 50, ZFormat::gzip);
    write_bytes(p, concat(bytes_of("NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 4 5\nencoding: gzip\n\n"), concat(a, b)));
    check_values(read_volume(p), s.expected);
  }
}

TEST_CASE("volume io: MetaImage: every type, both endians, .mha/.mhd, raw/compressed", "[io][volume]") {
  TempDir dir;
  int files = 0;
  for (const auto& t : kTypes)
    for (bool big : {false, true})
      for (bool compressed : {false, true})
        for (int layout = 0; layout < 3; ++layout) {  // 0 .mha LOCAL, 1 .mhd detached, 2 .mhd LOCAL
          const Samples s = make_samples(t.name);
          const auto& data = big ? s.be : s.le;
          const std::vector<uint8_t> payload = compressed ? deflate_bytes(data.data(), data.size(), ZFormat::zlib) : data;
          const size_t csize = compressed && big ? payload.size() : 0;
          const std::string base = std::string(t.name) + (big ? "_be" : "_le") + (compressed ? "_z" : "_raw") +
                                   std::to_string(layout);
          std::string path;
          if (layout == 1) {
            path = dir.file("mhd/" + base + ".mhd");
            const std::string rel = "data/" + base + (compressed ? ".zraw" : ".raw");
            write_text(path, met_header(t, big, compressed, rel, csize));
            write_bytes(dir.file("mhd/" + rel), payload);
          } else {
            path = dir.file(base + (layout == 0 ? ".mha" : ".mhd"));
            write_bytes(path, concat(bytes_of(met_header(t, big, compressed, "LOCAL", csize)), payload));
          }
          INFO(path);
          VolumeFileInfo info;
          const Volume v = read_volume(path, {}, &info);
          CHECK(v.sample_type == t.name);
          check_values(v, s.expected);
          check_geometry(v, kSpacing, kOrigin, kDir);
          CHECK(info.format == "metaimage");
          CHECK(info.space == "RAI");
          ++files;
        }
  CHECK(files == 96);
}

TEST_CASE("volume io: MetaImage: Position/Rotation keys, ElementByteOrderMSB, HeaderSize", "[io][volume]") {
  TempDir dir;
  const Samples s = make_samples("uint16");
  const std::string p = dir.file("alt.mhd");
  write_text(p, "NDims = 3\nDimSize = 3 4 5\nElementType = MET_USHORT\nElementSize = 0.5 1.25 2\n"
                "Position = 1 2 3\nRotation = 0 1 0 -1 0 0 0 0 1\nElementByteOrderMSB = True\nHeaderSize = 16\n"
                "ElementDataFile = alt.raw\n");
  write_bytes(dir.file("alt.raw"), concat(std::vector<uint8_t>(16, 0xAB), s.be));
  const Volume v = read_volume(p);
  check_values(v, s.expected);
  // axis 0 = (0,1,0), axis 1 = (-1,0,0)
  check_geometry(v, kSpacing, {1, 2, 3}, Mat3{{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}});
  // HeaderSize = -1: data at the end of the file
  write_text(dir.file("end.mhd"), "NDims = 3\nDimSize = 3 4 5\nElementType = MET_USHORT\nHeaderSize = -1\nElementDataFile = end.raw\n");
  write_bytes(dir.file("end.raw"), concat(std::vector<uint8_t>(5, 1), s.le));
  check_values(read_volume(dir.file("end.mhd")), s.expected);
}

TEST_CASE("volume io: NIfTI-1: every type, both endians, .nii/.nii.gz, sform/qform/pixdim", "[io][volume]") {
  TempDir dir;
  int files = 0;
  for (const auto& t : kTypes)
    for (bool big : {false, true})
      for (bool gz : {false, true})
        for (NiftiGeom g : {NiftiGeom::sform, NiftiGeom::qform, NiftiGeom::pixdim}) {
          const Samples s = make_samples(t.name);
          auto file = nifti_file(t, big, g, big ? s.be : s.le);
          if (gz) file = deflate_bytes(file.data(), file.size(), ZFormat::gzip);
          const std::string path = dir.file(std::string(t.name) + (big ? "_be" : "_le") + "_" +
                                            std::to_string(int(g)) + (gz ? ".nii.gz" : ".nii"));
          write_bytes(path, file);
          INFO(path);
          VolumeFileInfo info;
          const Volume v = read_volume(path, {}, &info);
          CHECK(v.sample_type == t.name);
          check_values(v, s.expected);
          CHECK(info.format == "nifti1");
          CHECK(info.endian == (t.size > 1 && big ? "big" : "little"));
          if (g == NiftiGeom::pixdim) check_geometry(v, kSpacing, {0, 0, 0}, identity3(), 1e-6);
          else check_geometry(v, kSpacing, kOrigin, kDir, 1e-6);
          ++files;
        }
  CHECK(files == 96);
}

TEST_CASE("volume io: NIfTI-1: qfac -1 flips the third axis, scl_slope/scl_inter apply, dim[0] = 4 with one frame", "[io][volume]") {
  TempDir dir;
  const TypeCase& t = kTypes[3];  // int16
  const Samples s = make_samples(t.name);
  {
    const std::string p = dir.file("qfac.nii");
    write_bytes(p, nifti_file(t, false, NiftiGeom::qform, s.le, 0, 0, -1));
    const Volume v = read_volume(p);
    Mat3 d = kDir;
    d[2][2] = -1;
    check_geometry(v, kSpacing, kOrigin, d, 1e-6);
    CHECK(v.transform_determinant() < 0);
  }
  {
    const std::string p = dir.file("scaled.nii");
    write_bytes(p, nifti_file(t, false, NiftiGeom::pixdim, s.le, 0.5f, -3.0f));
    const Volume v = read_volume(p);
    REQUIRE(v.data.size() == kN);
    for (size_t i = 0; i < kN; ++i) CHECK(v.data[i] == Approx(s.expected[i] * 0.5 - 3.0));
  }
  {
    const std::string p = dir.file("identity_scale.nii");
    write_bytes(p, nifti_file(t, false, NiftiGeom::pixdim, s.le, 1.0f, 0.0f));
    check_values(read_volume(p), s.expected);
  }
  {
    auto f = nifti_file(t, true, NiftiGeom::pixdim, s.be);
    f[41] = 4;  // dim[0] = 4 (big-endian int16 at 40)
    f[49] = 1;  // dim[4] = 1
    const std::string p = dir.file("frame.nii");
    write_bytes(p, f);
    check_values(read_volume(p), s.expected);
    f[49] = 2;  // two frames: not a 3-D volume
    write_bytes(p, f);
    require_error(p, "dim[4] = 2");
  }
}

TEST_CASE("volume io: raw: every type, both endians, header bytes, .raw.gz, forced raw", "[io][volume]") {
  TempDir dir;
  for (const auto& t : kTypes)
    for (bool big : {false, true}) {
      const Samples s = make_samples(t.name);
      const auto& data = big ? s.be : s.le;
      VolumeReadOptions o;
      o.raw_dims = kDims;
      o.raw_type = t.name;
      o.raw_endian = big ? "big" : "little";
      o.raw_spacing = kSpacing;
      o.raw_header_bytes = 13;
      const auto with_header = concat(std::vector<uint8_t>(13, 7), data);
      const std::string p = dir.file(std::string(t.name) + (big ? "_be" : "_le") + ".raw");
      write_bytes(p, with_header);
      INFO(p);
      Volume v = read_volume(p, o);
      CHECK(v.sample_type == t.name);
      check_values(v, s.expected);
      check_geometry(v, kSpacing, {0, 0, 0}, identity3());
      const std::string pg = p + ".gz";
      write_bytes(pg, deflate_bytes(with_header.data(), with_header.size(), ZFormat::gzip));
      check_values(read_volume(pg, o), s.expected);
      const std::string pf = dir.file(std::string(t.name) + (big ? "_be" : "_le") + ".bin");
      write_bytes(pf, with_header);
      o.force_raw = true;
      check_values(read_volume(pf, o), s.expected);
    }
}

TEST_CASE("volume io: write_nrrd round-trips through the reader, raw and gzip, plain and oriented", "[io][volume]") {
  TempDir dir;
  Volume v = make_volume(3, 4, 5);
  for (size_t i = 0; i < v.data.size(); ++i) v.data[i] = float(i) * 0.25f - 3.1f;
  v.data[7] = std::numeric_limits<float>::max();
  v.data[8] = -std::numeric_limits<float>::denorm_min();
  for (bool oriented : {false, true})
    for (bool gz : {false, true}) {
      v.spacing = oriented ? kSpacing : std::array<double, 3>{0.1, 0.2, 0.3};
      v.origin = oriented ? kOrigin : std::array<double, 3>{0, 0, 0};
      v.direction = oriented ? kDir : identity3();
      const std::string p = dir.file(std::string("w") + (oriented ? "o" : "p") + (gz ? "g" : "r") + ".nrrd");
      write_nrrd(p, v, gz);
      const Volume r = read_volume(p);
      REQUIRE(r.dims == v.dims);
      CHECK(std::memcmp(r.data.data(), v.data.data(), v.data.size() * 4) == 0);
      check_geometry(r, v.spacing, v.origin, v.direction, 1e-12);
      const auto first = read_bytes(p);
      write_nrrd(p, v, gz);  // deterministic bytes
      CHECK(read_bytes(p) == first);
    }
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path)) entries += e.path().filename().string()[0] == '.';
  CHECK(entries == 0);  // no temporaries left behind
}

TEST_CASE("volume io: volume errors: missing file, unknown extension, raw options", "[io][volume][errors]") {
  TempDir dir;
  for (const char* ext : {".nrrd", ".nhdr", ".mha", ".mhd", ".nii", ".nii.gz", ".raw", ".xyz"})
    require_error(dir.file(std::string("missing") + ext), "no such file");
  require_error(dir.path.string(), "is a directory");
  write_text(dir.file("data.xyz"), "hello");
  require_error(dir.file("data.xyz"), "unknown volume file extension '.xyz'");
  write_text(dir.file("noext"), "hello");
  require_error(dir.file("noext"), "unknown volume file extension");
  write_bytes(dir.file("r.raw"), std::vector<uint8_t>(60, 0));
  require_error(dir.file("r.raw"), "--dims", ErrorKind::usage);
  VolumeReadOptions o;
  o.raw_dims = kDims;
  require_error(dir.file("r.raw"), "--type", ErrorKind::usage, o);
  o.raw_type = "uint16";
  require_error(dir.file("r.raw"), "does not match", ErrorKind::input, o);
  o.raw_type = "uint8";
  CHECK_NOTHROW(read_volume(dir.file("r.raw"), o));
  o.raw_header_bytes = 1;
  require_error(dir.file("r.raw"), "does not match", ErrorKind::input, o);
}

TEST_CASE("volume io: volume errors: unsupported types and encodings", "[io][volume][errors]") {
  TempDir dir;
  const auto nrrd = [&](const std::string& name, const std::string& fields, const std::vector<uint8_t>& data) {
    const std::string p = dir.file(name);
    write_bytes(p, concat(bytes_of("NRRD0004\n" + fields + "\n"), data));
    return p;
  };
  const std::vector<uint8_t> zeros(480, 0);
  require_error(nrrd("i64.nrrd", "type: int64\ndimension: 3\nsizes: 3 4 5\nencoding: raw\n", zeros),
                "unsupported NRRD sample type 'int64'");
  require_error(nrrd("block.nrrd", "type: block\ndimension: 3\nsizes: 3 4 5\nencoding: raw\n", zeros),
                "unsupported NRRD sample type 'block'");
  require_error(nrrd("bz.nrrd", "type: uint8\ndimension: 3\nsizes: 3 4 5\nencoding: bzip2\n", zeros),
                "unsupported NRRD encoding 'bzip2'");
  require_error(nrrd("ascii.nrrd", "type: uint8\ndimension: 3\nsizes: 3 4 5\nencoding: ascii\n", zeros),
                "unsupported NRRD encoding 'ascii'");
  require_error(nrrd("dim4.nrrd", "type: uint8\ndimension: 4\nsizes: 2 3 4 5\nencoding: raw\n", zeros),
                "dimension 4 is not supported");
  write_bytes(dir.file("ll.mha"), concat(bytes_of("NDims = 3\nDimSize = 3 4 5\nElementType = MET_LONG_LONG\nElementDataFile = LOCAL\n"), zeros));
  require_error(dir.file("ll.mha"), "unsupported MetaImage ElementType 'MET_LONG_LONG'");
  write_bytes(dir.file("nd2.mha"), concat(bytes_of("NDims = 2\nDimSize = 3 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n"), zeros));
  require_error(dir.file("nd2.mha"), "NDims 2 is not supported");
  auto nii = nifti_file(kTypes[0], false, NiftiGeom::pixdim, std::vector<uint8_t>(60, 0));
  nii[70] = 128;  // RGB24
  write_bytes(dir.file("rgb.nii"), nii);
  require_error(dir.file("rgb.nii"), "unsupported NIfTI datatype 128");
  nii = nifti_file(kTypes[0], false, NiftiGeom::pixdim, std::vector<uint8_t>(60, 0));
  std::memcpy(nii.data() + 344, "ni1\0", 4);
  write_bytes(dir.file("pair.nii"), nii);
  require_error(dir.file("pair.nii"), ".hdr/.img");
}

TEST_CASE("volume io: volume errors: bad magic, truncated headers and data, corrupt or short compressed streams", "[io][volume][errors]") {
  TempDir dir;
  const Samples s = make_samples("int16");
  const std::string h = "NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 4 5\nendian: little\n";
  write_text(dir.file("magic.nrrd"), "NRRX0004\ntype: int16\n\n");
  require_error(dir.file("magic.nrrd"), "not a NRRD file");
  write_text(dir.file("empty.nrrd"), "");
  require_error(dir.file("empty.nrrd"), "not a NRRD file");
  write_text(dir.file("noend.nrrd"), h + "encoding: raw\n");
  require_error(dir.file("noend.nrrd"), "no empty line");
  // raw data one byte short
  write_bytes(dir.file("short.nrrd"), concat(bytes_of(h + "encoding: raw\n\n"), std::vector<uint8_t>(s.le.begin(), s.le.end() - 1)));
  require_error(dir.file("short.nrrd"), "data is truncated");
  // gzip stream cut in half
  const auto gz = deflate_bytes(s.le.data(), s.le.size(), ZFormat::gzip);
  write_bytes(dir.file("cut.nrrd"), concat(bytes_of(h + "encoding: gzip\n\n"), std::vector<uint8_t>(gz.begin(), gz.begin() + long(gz.size() / 2))));
  require_error(dir.file("cut.nrrd"), "compressed data is truncated");
  // a complete gzip stream holding fewer bytes than the sizes say
  const auto gz_short = deflate_bytes(s.le.data(), s.le.size() - 2, ZFormat::gzip);
  write_bytes(dir.file("gzshort.nrrd"), concat(bytes_of(h + "encoding: gzip\n\n"), gz_short));
  require_error(dir.file("gzshort.nrrd"), "ends after 118 of 120 bytes");
  // garbage instead of a gzip stream
  write_bytes(dir.file("corrupt.nrrd"), concat(bytes_of(h + "encoding: gzip\n\n"), bytes_of("this is not compressed data at all")));
  require_error(dir.file("corrupt.nrrd"), "corrupt");
  // decompression bomb guard: far more data than declared is fine, only the declared bytes are produced
  std::vector<uint8_t> big(1 << 22, 0);
  const auto bomb = deflate_bytes(big.data(), big.size(), ZFormat::gzip);
  write_bytes(dir.file("bomb.nrrd"), concat(bytes_of(h + "encoding: gzip\n\n"), bomb));
  CHECK(read_volume(dir.file("bomb.nrrd")).data.size() == kN);
  // detached data file missing or short
  write_text(dir.file("nodata.nhdr"), h + "encoding: raw\ndata file: nodata.raw\n");
  require_error(dir.file("nodata.nhdr"), "nodata.raw: no such file");
  write_text(dir.file("nofield.nhdr"), h + "encoding: raw\n");
  require_error(dir.file("nofield.nhdr"), "no empty line");
  write_text(dir.file("sh.mhd"), "NDims = 3\nDimSize = 3 4 5\nElementType = MET_SHORT\nElementDataFile = sh.raw\n");
  write_bytes(dir.file("sh.raw"), std::vector<uint8_t>(100, 0));
  require_error(dir.file("sh.mhd"), "data is truncated");
  write_text(dir.file("noedf.mha"), "NDims = 3\nDimSize = 3 4 5\nElementType = MET_SHORT\n");
  require_error(dir.file("noedf.mha"), "no ElementDataFile");
  const auto zl = deflate_bytes(s.le.data(), s.le.size(), ZFormat::zlib);
  write_bytes(dir.file("csize.mha"), concat(bytes_of("NDims = 3\nDimSize = 3 4 5\nElementType = MET_SHORT\nCompressedData = True\n"
                                                     "CompressedDataSize = 9999\nElementDataFile = LOCAL\n"), zl));
  require_error(dir.file("csize.mha"), "CompressedDataSize 9999");
  write_bytes(dir.file("zcut.mha"), concat(bytes_of("NDims = 3\nDimSize = 3 4 5\nElementType = MET_SHORT\nCompressedData = True\nElementDataFile = LOCAL\n"),
                                           std::vector<uint8_t>(zl.begin(), zl.begin() + 10)));
  require_error(dir.file("zcut.mha"), "compressed data is truncated");
  // NIfTI
  write_bytes(dir.file("tiny.nii"), std::vector<uint8_t>(100, 0));
  require_error(dir.file("tiny.nii"), "header is truncated");
  auto nii = nifti_file(kTypes[3], false, NiftiGeom::pixdim, s.le);
  write_bytes(dir.file("cut.nii"), std::vector<uint8_t>(nii.begin(), nii.end() - 3));
  require_error(dir.file("cut.nii"), "data is truncated");
  auto nz = deflate_bytes(nii.data(), nii.size() - 3, ZFormat::gzip);
  write_bytes(dir.file("cut.nii.gz"), nz);
  require_error(dir.file("cut.nii.gz"), "ends after");
  auto bad = nii;
  bad[0] = 1;
  write_bytes(dir.file("sizeof.nii"), bad);
  require_error(dir.file("sizeof.nii"), "sizeof_hdr is not 348");
  bad = nii;
  std::memcpy(bad.data() + 344, "abcd", 4);
  write_bytes(dir.file("nomagic.nii"), bad);
  require_error(dir.file("nomagic.nii"), "magic");
  bad = nii;
  const float vo = 100.0f;
  std::memcpy(bad.data() + 108, &vo, 4);
  write_bytes(dir.file("voxoff.nii"), bad);
  require_error(dir.file("voxoff.nii"), "vox_offset 100 is invalid");
  write_text(dir.file("text.nii.gz"), "plain text, not gzip");
  require_error(dir.file("text.nii.gz"), "corrupt");
}

TEST_CASE("volume io: volume errors: bad dims, memory bound and malformed numbers", "[io][volume][errors]") {
  TempDir dir;
  const auto nrrd = [&](const std::string& name, const std::string& sizes, const std::string& extra = "") {
    const std::string p = dir.file(name);
    write_text(p, "NRRD0004\ntype: float\ndimension: 3\nsizes: " + sizes + "\n" + extra + "encoding: raw\n\n");
    return p;
  };
  require_error(nrrd("zero.nrrd", "3 0 5"), "size 0 of axis 1 is not positive");
  require_error(nrrd("neg.nrrd", "3 4 -5"), "size -5 of axis 2 is not positive");
  require_error(nrrd("ovf.nrrd", "4294967296 4294967296 16"), "overflow");
  require_error(nrrd("huge.nrrd", "100000 100000 100000"), "needs 4000000000000000 bytes");
  VolumeReadOptions small;
  small.max_memory_bytes = 1000;
  require_error(nrrd("mem.nrrd", "10 10 10"), "needs 4000 bytes of memory, more than the limit of 1000", ErrorKind::input, small);
  // the bound is checked before anything is read: the file has no data at all
  require_error(nrrd("nodata.nrrd", "10 10 10"), "data is truncated");
  require_error(nrrd("malf.nrrd", "3 x 5"), "malformed integer 'x' in NRRD field 'sizes'");
  require_error(nrrd("frac.nrrd", "3 4.5 5"), "malformed integer '4.5'");
  require_error(nrrd("count.nrrd", "3 4"), "'sizes' needs 3 numbers");
  require_error(nrrd("sp.nrrd", "3 4 5", "spacings: 1 abc 1\n"), "malformed number 'abc' in NRRD field 'spacings'");
  require_error(nrrd("sp0.nrrd", "3 4 5", "spacings: 1 0 1\n"), "spacing '0' of axis 1");
  require_error(nrrd("dir.nrrd", "3 4 5", "space directions: (1,0,0) (0,1,0)\n"), "needs 3 vectors");
  require_error(nrrd("dir2.nrrd", "3 4 5", "space directions: (1,0,0) (0,1,x) (0,0,1)\n"), "malformed number 'x'");
  require_error(nrrd("dir3.nrrd", "3 4 5", "space directions: (1,0,0) (0,0,0) (0,0,1)\n"), "zero or non-finite length");
  require_error(nrrd("org.nrrd", "3 4 5", "space origin: (1,2\n"), "unterminated vector");
  require_error(nrrd("dimf.nrrd", "3 4 5", "byte skip: many\n"), "malformed integer 'many'");
  write_text(dir.file("m.mha"), "NDims = 3\nDimSize = 3 4 5\nElementType = MET_UCHAR\nElementSpacing = 1 q 1\nElementDataFile = LOCAL\n");
  require_error(dir.file("m.mha"), "malformed number 'q' in MetaImage ElementSpacing");
  write_text(dir.file("m2.mha"), "NDims = three\nElementDataFile = LOCAL\n");
  require_error(dir.file("m2.mha"), "malformed integer 'three'");
  write_text(dir.file("m3.mha"), "NDims = 3\nDimSize = 3 -4 5\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  require_error(dir.file("m3.mha"), "not positive");
  auto nii = nifti_file(kTypes[0], false, NiftiGeom::pixdim, std::vector<uint8_t>(60, 0));
  nii[44] = 0;  // dim[2] = 0
  write_bytes(dir.file("zero.nii"), nii);
  require_error(dir.file("zero.nii"), "size 0 of axis 1");
  nii = nifti_file(kTypes[0], false, NiftiGeom::pixdim, std::vector<uint8_t>(60, 0));
  const float zero = 0;
  std::memcpy(nii.data() + 84, &zero, 4);  // pixdim[2] = 0
  write_bytes(dir.file("pix.nii"), nii);
  require_error(dir.file("pix.nii"), "pixdim[2] = 0");
}

TEST_CASE("volume io: NaN and Inf samples are refused with count and first index, or replaced with nan_as", "[io][volume][errors]") {
  TempDir dir;
  std::vector<float> vals(kN, 1.0f);
  vals[14] = std::numeric_limits<float>::quiet_NaN();  // index 14 = (2,0,1)
  vals[30] = std::numeric_limits<float>::infinity();
  vals[59] = -std::numeric_limits<float>::infinity();
  std::vector<uint8_t> raw(kN * 4);
  std::memcpy(raw.data(), vals.data(), raw.size());
  const std::string p = dir.file("nan.nrrd");
  write_bytes(p, concat(bytes_of("NRRD0004\ntype: float\ndimension: 3\nsizes: 3 4 5\nendian: little\nencoding: raw\n\n"), raw));
  require_error(p, "3 samples are NaN or infinite (first at index 14 = (2,0,1))");
  VolumeReadOptions o;
  o.nan_as = -7.5f;
  VolumeFileInfo info;
  const Volume v = read_volume(p, o, &info);
  CHECK(v.data[14] == -7.5f);
  CHECK(v.data[30] == -7.5f);
  CHECK(v.data[59] == -7.5f);
  CHECK(v.data[0] == 1.0f);
  CHECK(info.replaced_nonfinite == 3);
  // float64 values beyond float range become Inf and are refused too
  std::vector<double> d(kN, 2.0);
  d[5] = 1e300;
  std::vector<uint8_t> rd(kN * 8);
  std::memcpy(rd.data(), d.data(), rd.size());
  const std::string q = dir.file("big.mha");
  write_bytes(q, concat(bytes_of("NDims = 3\nDimSize = 3 4 5\nElementType = MET_DOUBLE\nElementDataFile = LOCAL\n"), rd));
  require_error(q, "1 sample is NaN or infinite (first at index 5 = (2,1,0))");
}

TEST_CASE("volume io: readers never crash on truncated or bit-flipped files", "[io][volume][errors]") {
  TempDir dir;
  const Samples s = make_samples("int16");
  const TypeCase& t = kTypes[3];
  std::vector<std::pair<std::string, std::vector<uint8_t>>> seeds;
  seeds.push_back({"a.nrrd", concat(bytes_of(nrrd_header(t, false, false, true) + "\n"), s.le)});
  const auto gz = deflate_bytes(s.le.data(), s.le.size(), ZFormat::gzip);
  seeds.push_back({"b.nrrd", concat(bytes_of(nrrd_header(t, true, true, false) + "\n"), gz)});
  seeds.push_back({"c.mha", concat(bytes_of(met_header(t, false, false, "LOCAL")), s.le)});
  const auto zl = deflate_bytes(s.le.data(), s.le.size(), ZFormat::zlib);
  seeds.push_back({"d.mha", concat(bytes_of(met_header(t, false, true, "LOCAL")), zl)});
  const auto nii = nifti_file(t, false, NiftiGeom::qform, s.le);
  seeds.push_back({"e.nii", nii});
  seeds.push_back({"f.nii.gz", deflate_bytes(nii.data(), nii.size(), ZFormat::gzip)});
  VolumeReadOptions o;
  o.max_memory_bytes = 1 << 26;
  std::mt19937 rng(12345);
  size_t runs = 0, ok = 0, errors = 0;
  auto attempt = [&](const std::string& p) {
    ++runs;
    try {
      read_volume(p, o);
      ++ok;
    } catch (const Error& e) {
      ++errors;
      CHECK_THAT(std::string(e.what()), Contains(p));
    }
  };
  for (const auto& [name, bytes] : seeds) {
    const std::string p = dir.file(name);
    for (size_t len = 0; len < bytes.size(); ++len) {
      write_bytes(p, std::vector<uint8_t>(bytes.begin(), bytes.begin() + long(len)));
      attempt(p);
    }
    for (int k = 0; k < 300; ++k) {
      auto m = bytes;
      const int flips = 1 + int(rng() % 4);
      for (int f = 0; f < flips; ++f) m[rng() % m.size()] ^= uint8_t(1u << (rng() % 8));
      write_bytes(p, m);
      attempt(p);
    }
  }
  CHECK(runs == ok + errors);
  CHECK(errors > 0);
  CHECK(ok > 0);
}

// ---- the real volumes (shared/data) ----
namespace {
std::string shared_data(const std::string& name) { return std::string(IVMESH_SHARED_DIR) + "/data/" + name; }

struct Range {
  float lo, hi;
};
Range range_of(const Volume& v) {
  Range r{v.data[0], v.data[0]};
  for (float x : v.data) r.lo = std::min(r.lo, x), r.hi = std::max(r.hi, x);
  return r;
}
}  // namespace

TEST_CASE("volume io: real volumes in shared/data read with the documented dims, types, spacing and ranges", "[io][volume][data]") {
  struct Expect {
    const char* file;
    std::array<int64_t, 3> dims;
    const char* type;
    std::array<double, 3> spacing;
    double lo, hi;
  };
  const Expect table[] = {
      {"ct_head_promed0051.nrrd", {256, 256, 108}, "int16", {0.9570312, 0.9570312, 1.5}, -1024, 2986},
      {"mri_t1_colin27.nrrd", {181, 217, 181}, "uint8", {1, 1, 1}, 0, 254},
      {"ct_engine.nrrd", {256, 256, 128}, "uint8", {1, 1, 1}, 0, 255},
      {"hydrogen_orbital.nrrd", {64, 64, 64}, "float32", {1, 1, 1}, 0, 1},
      {"frog_tissue_labels.nrrd", {250, 235, 136}, "uint8", {2, 2, 1.5}, 0, 29},
  };
  int found = 0;
  for (const auto& e : table) {
    const std::string p = shared_data(e.file);
    if (!fs::exists(p)) {
      WARN("missing " << p << ": skipped");
      continue;
    }
    ++found;
    INFO(p);
    VolumeFileInfo info;
    const Volume v = read_volume(p, {}, &info);
    CHECK(v.dims == e.dims);
    CHECK(v.sample_type == e.type);
    CHECK(info.encoding == "gzip");
    for (int a = 0; a < 3; ++a) CHECK(v.spacing[a] == Approx(e.spacing[a]).epsilon(1e-7));
    const Range r = range_of(v);
    CHECK(r.lo == Approx(e.lo).margin(1e-4));
    CHECK(r.hi == Approx(e.hi).margin(1e-4));
    if (std::string(e.file) == "mri_t1_colin27.nrrd") {
      check_geometry(v, {1, 1, 1}, {-90, -125, -71}, identity3());
      CHECK(info.space == "right-anterior-superior");
    } else {
      CHECK(v.origin == std::array<double, 3>{0, 0, 0});
      CHECK(v.direction == identity3());
    }
    if (std::string(e.file) == "frog_tissue_labels.nrrd") {
      size_t n13 = 0, n6 = 0;
      for (float x : v.data) n13 += x == 13.0f, n6 += x == 6.0f;
      CHECK(n13 == 110146);
      CHECK(n6 == 9254);
    }
  }
  if (found == 0) SUCCEED("no shared data present");
}
