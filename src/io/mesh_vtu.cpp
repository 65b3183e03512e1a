// VTK XML UnstructuredGrid (.vtu), little endian, UInt64 headers.
// Writer: Points Float64; connectivity/offsets Int32 when they fit, else Int64; types UInt8; cell
// data `region`, `tag`, `dim` (Int32). Cells: tets (10), hexes (12), then the boundary faces as
// triangles (5) and quads (9). Data is raw appended by default (offsets count from the byte after
// the '_' marker), zlib-compressed in VTK's block layout (vtkZLibDataCompressor, which ParaView and
// meshio read; each offset is filled in once the compressed sizes are known, into a field
// reserved after `offset="`: the digits, `"/>`, then spaces, as meshio matches offsets by their
// exact text), or uncompressed (vtu_compress false), or base64 inline, uncompressed (header and data
// encoded separately, as VTK does).
// Labels mode (Mesh::has_label_pairs): two more Int32 cell arrays after `dim`, `label_a` and
// `label_b`, each triangle's label pair (A < B, 0 = outside; −1 on the volume cells); `region` is
// the tet's label and `tag` the triangle's interface number. The reader restores tri_labels from
// them.
// Reader: one Piece; ascii, binary (inline base64) and appended (raw or base64) DataArrays; UInt32
// or UInt64 headers; vtkZLibDataCompressor; either byte order. Every size is checked against the
// bytes actually present before anything is allocated from it.
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "io/atomic_file.hpp"
#include "io/base64.hpp"
#include "io/mesh_io_detail.hpp"

static_assert(std::endian::native == std::endian::little, "the VTU writer assumes a little-endian host");

namespace ivmesh::detail {

namespace {

// ---------------------------------------------------------------- writer

class Sink {
 public:
  virtual ~Sink() = default;
  virtual void write(const void* p, size_t n) = 0;
};

class RawSink : public Sink {
 public:
  explicit RawSink(OutBuf& o) : o_(o) {}
  void write(const void* p, size_t n) override { o_.raw(p, n); }

 private:
  OutBuf& o_;
};

// Streams base64: encodes whole 3-byte groups as they come, the remainder at finish().
class Base64Sink : public Sink {
 public:
  explicit Base64Sink(OutBuf& o) : o_(o) {}
  void write(const void* p, size_t n) override {
    pending_.append(static_cast<const char*>(p), n);
    if (pending_.size() >= kChunk) drain(false);
  }
  void finish() { drain(true); }

 private:
  void drain(bool all) {
    const size_t n = all ? pending_.size() : pending_.size() / 3 * 3;
    enc_.clear();
    base64_encode_append(enc_, pending_.data(), n);
    o_.put(enc_);
    pending_.erase(0, n);
  }
  static constexpr size_t kChunk = size_t(3) << 18;
  OutBuf& o_;
  std::string pending_, enc_;
};

// Streams zlib blocks in VTK's layout: a UInt64 header [blocks, block size, size of a partial last
// block (0: the last is full), compressed size of each block], then the blocks. The sizes are known
// only after compressing, so the header is reserved first and filled in by finish(). Blocks are
// compressed a batch at a time on all threads (each block alone, so the bytes do not depend on the
// thread count).
class ZlibSink : public Sink {
 public:
  ZlibSink(OutBuf& o, uint64_t bytes) : o_(o), header_at_(o.tell()), threads_(thread_count()) {
    const uint64_t nblocks = (bytes + kBlock - 1) / kBlock;
    header_.assign(3 + nblocks, 0);
    header_[0] = nblocks;
    header_[1] = kBlock;
    header_[2] = bytes % kBlock;
    o_.raw(header_.data(), header_.size() * sizeof(uint64_t));
    batch_.resize(size_t(2 * threads_));
    packed_.resize(batch_.size());
  }
  void write(const void* p, size_t n) override {
    const char* c = static_cast<const char*>(p);
    while (n > 0) {
      std::string& block = batch_[filled_];
      const size_t take = std::min(n, kBlock - block.size());
      block.append(c, take);
      c += take;
      n -= take;
      if (block.size() == kBlock && ++filled_ == batch_.size()) compress_batch();
    }
  }
  void finish() {
    if (!batch_[filled_].empty()) ++filled_;
    compress_batch();
    if (done_ + 3 != header_.size()) throw internal_error("VTU writer: an array is shorter than declared");
    o_.patch(header_at_, header_.data(), header_.size() * sizeof(uint64_t));
  }

 private:
  void compress_batch() {
    if (done_ + 3 + filled_ > header_.size()) throw internal_error("VTU writer: an array is longer than declared");
    parallel_tasks(filled_, threads_, [&](int, size_t b) {
      uLongf n = compressBound(uLong(batch_[b].size()));
      packed_[b].resize(n);
      // Level 1: most of the size gain of the default level at a fraction of its time.
      const Bytef* in = reinterpret_cast<const Bytef*>(batch_[b].data());
      if (compress2(packed_[b].data(), &n, in, uLong(batch_[b].size()), 1) != Z_OK)
        throw internal_error("VTU writer: zlib compress failed");
      packed_[b].resize(n);
    });
    for (size_t b = 0; b < filled_; ++b) {
      header_[3 + done_++] = packed_[b].size();
      o_.raw(packed_[b].data(), packed_[b].size());
      batch_[b].clear();
    }
    filled_ = 0;
  }
  static constexpr size_t kBlock = size_t(1) << 20;
  OutBuf& o_;
  uint64_t header_at_;
  int threads_;
  std::vector<uint64_t> header_;
  std::vector<std::string> batch_;       // blocks waiting to be compressed (batch_[filled_] filling)
  std::vector<std::vector<Bytef>> packed_;
  size_t filled_ = 0, done_ = 0;
};

struct OutArray {
  const char* name;
  const char* type;
  int components;
  uint64_t bytes;
  std::function<void(Sink&)> produce;
};

// Converts and streams `n` values in chunks.
template <class T, class F>
void stream_values(Sink& s, size_t n, F value) {
  constexpr size_t kBlock = 1 << 14;
  T buf[kBlock];
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    buf[k++] = value(i);
    if (k == kBlock) {
      s.write(buf, sizeof buf);
      k = 0;
    }
  }
  if (k) s.write(buf, k * sizeof(T));
}

constexpr size_t kOffsetField = 24;  // any uint64, `"/>`, padding spaces

void write_base64_array(OutBuf& o, const OutArray& a) {
  o.put(" format=\"binary\">\n");
  {
    Base64Sink h(o);
    const uint64_t n = a.bytes;
    h.write(&n, sizeof n);
    h.finish();
  }
  Base64Sink d(o);
  a.produce(d);
  d.finish();
  o.put("\n        </DataArray>\n");
}

// The AppendedData section: each array (its size header and raw data, or its zlib blocks) at an
// offset from the byte after '_', written into the placeholder that emit() left for it.
void write_appended(OutBuf& o, const std::vector<std::pair<const OutArray*, uint64_t>>& arrays, bool compress) {
  o.put("  <AppendedData encoding=\"raw\">\n   _");
  const uint64_t start = o.tell();
  std::vector<uint64_t> offsets;
  for (const auto& [a, where] : arrays) {
    offsets.push_back(o.tell() - start);
    if (compress) {
      ZlibSink z(o, a->bytes);
      a->produce(z);
      z.finish();
    } else {
      RawSink raw(o);
      o.pod(a->bytes);
      a->produce(raw);
    }
  }
  o.put("\n  </AppendedData>\n");
  for (size_t i = 0; i < arrays.size(); ++i) {
    std::string field = std::to_string(offsets[i]) + "\"/>";
    field.resize(kOffsetField, ' ');
    o.patch(arrays[i].second, field.data(), kOffsetField);
  }
}

}  // namespace

void write_vtu(const std::string& path, const Mesh& mesh, const MeshWriteOptions& options) {
  const size_t nv = mesh.num_vertices();
  const size_t nt = mesh.num_tets(), nh = mesh.num_hexes(), nf3 = mesh.num_tris(), nf4 = mesh.num_quads();
  const size_t nc = nt + nh + nf3 + nf4;
  const size_t nconn = mesh.tets.size() + mesh.hexes.size() + mesh.tris.size() + mesh.quads.size();
  const bool wide = nconn > size_t(INT32_MAX);
  const size_t isz = wide ? 8 : 4;
  // Cell c's type, its vertex count, its region and its tag.
  const size_t b1 = nt, b2 = nt + nh, b3 = nt + nh + nf3;
  auto val = [](const std::vector<int32_t>& v, size_t i) { return i < v.size() ? v[i] : 0; };
  auto conn_at = [&](size_t i) -> uint32_t {
    size_t j = i;
    if (j < mesh.tets.size()) return mesh.tets[j];
    j -= mesh.tets.size();
    if (j < mesh.hexes.size()) return mesh.hexes[j];
    j -= mesh.hexes.size();
    if (j < mesh.tris.size()) return mesh.tris[j];
    return mesh.quads[j - mesh.tris.size()];
  };
  auto offset_at = [&](size_t c) -> uint64_t {  // end offset of cell c
    if (c < b1) return 4 * (c + 1);
    if (c < b2) return 4 * nt + 8 * (c - b1 + 1);
    if (c < b3) return 4 * nt + 8 * nh + 3 * (c - b2 + 1);
    return 4 * nt + 8 * nh + 3 * nf3 + 4 * (c - b3 + 1);
  };
  auto produce_int = [&](Sink& s, size_t n, auto f) {
    if (wide)
      stream_values<int64_t>(s, n, [&](size_t i) { return int64_t(f(i)); });
    else
      stream_values<int32_t>(s, n, [&](size_t i) { return int32_t(f(i)); });
  };
  const char* itype = wide ? "Int64" : "Int32";
  std::vector<OutArray> points = {
      {"Points", "Float64", 3, uint64_t(nv) * 24, [&](Sink& s) {
         stream_values<double>(s, 3 * nv, [&](size_t i) {
           const size_t v = i / 3;
           const size_t k = i % 3;
           return k == 0 ? mesh.x[v] : k == 1 ? mesh.y[v] : mesh.z[v];
         });
       }}};
  std::vector<OutArray> cells = {
      {"connectivity", itype, 1, uint64_t(nconn) * isz, [&](Sink& s) { produce_int(s, nconn, conn_at); }},
      {"offsets", itype, 1, uint64_t(nc) * isz, [&](Sink& s) { produce_int(s, nc, offset_at); }},
      {"types", "UInt8", 1, uint64_t(nc), [&](Sink& s) {
         stream_values<uint8_t>(s, nc, [&](size_t c) { return uint8_t(c < b1 ? 10 : c < b2 ? 12 : c < b3 ? 5 : 9); });
       }}};
  std::vector<OutArray> celldata = {
      {"region", "Int32", 1, uint64_t(nc) * 4, [&](Sink& s) {
         stream_values<int32_t>(s, nc, [&](size_t c) {
           return c < b1 ? val(mesh.tet_region, c) : c < b2 ? val(mesh.hex_region, c - b1) : 0;
         });
       }},
      {"tag", "Int32", 1, uint64_t(nc) * 4, [&](Sink& s) {
         stream_values<int32_t>(s, nc, [&](size_t c) {
           return c < b2 ? 0 : c < b3 ? val(mesh.tri_tag, c - b2) : val(mesh.quad_tag, c - b3);
         });
       }},
      {"dim", "Int32", 1, uint64_t(nc) * 4,
       [&](Sink& s) { stream_values<int32_t>(s, nc, [&](size_t c) { return int32_t(c < b2 ? 3 : 2); }); }}};
  if (mesh.has_label_pairs())
    for (const int side : {0, 1}) {
      auto produce = [&mesh, side, nc, b2, b3](Sink& s) {
        stream_values<int32_t>(s, nc, [&](size_t c) {
          const size_t i = 2 * (c - b2) + size_t(side);
          return c < b2 || c >= b3 || i >= mesh.tri_labels.size() ? -1 : mesh.tri_labels[i];
        });
      };
      celldata.push_back({side ? "label_b" : "label_a", "Int32", 1, uint64_t(nc) * 4, produce});
    }

  AtomicFile file(path);
  OutBuf o(file.stream());
  const bool compress = options.vtu_compress && !options.vtu_base64;
  o.put("<?xml version=\"1.0\"?>\n");
  o.put("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"");
  o.put(compress ? " compressor=\"vtkZLibDataCompressor\">\n" : ">\n");
  o.put("  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"").num(uint64_t(nv)).put("\" NumberOfCells=\"");
  o.num(uint64_t(nc)).put("\">\n");
  std::vector<std::pair<const OutArray*, uint64_t>> appended;  // with where its offset goes
  auto emit = [&](const OutArray& a) {
    o.put("        <DataArray type=\"").put(a.type).put("\" Name=\"").put(a.name).put('"');
    if (a.components != 1) o.put(" NumberOfComponents=\"").num(a.components).put('"');
    if (options.vtu_base64) return write_base64_array(o, a);
    o.put(" format=\"appended\" offset=\"");
    appended.push_back({&a, o.tell()});
    o.put("0\"/>").put(std::string(kOffsetField - 4, ' ')).put('\n');
  };
  o.put("      <Points>\n");
  for (const auto& a : points) emit(a);
  o.put("      </Points>\n      <Cells>\n");
  for (const auto& a : cells) emit(a);
  o.put("      </Cells>\n      <CellData Scalars=\"region\">\n");
  for (const auto& a : celldata) emit(a);
  o.put("      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n");
  if (!options.vtu_base64) write_appended(o, appended, compress);
  o.put("</VTKFile>\n");
  o.flush();
  file.commit();
}

// ---------------------------------------------------------------- reader

namespace {

struct XmlTag {
  std::string name;
  std::map<std::string, std::string> attrs;
  bool closing = false, self_closing = false;
  size_t end = 0;  // position after '>'
};

[[noreturn]] void bad(const std::string& path, const std::string& why) { throw input_error(path + ": " + why); }

// Next element tag at or after pos (comments, declarations and text are skipped). False at end.
bool next_tag(const std::string& path, std::string_view s, size_t& pos, XmlTag& tag) {
  for (;;) {
    const size_t lt = s.find('<', pos);
    if (lt == std::string_view::npos) return false;
    if (s.compare(lt, 4, "<!--") == 0) {
      const size_t e = s.find("-->", lt + 4);
      if (e == std::string_view::npos) bad(path, "unterminated XML comment");
      pos = e + 3;
      continue;
    }
    if (s.compare(lt, 2, "<?") == 0 || s.compare(lt, 2, "<!") == 0) {
      const size_t e = s.find('>', lt);
      if (e == std::string_view::npos) bad(path, "unterminated XML declaration");
      pos = e + 1;
      continue;
    }
    size_t i = lt + 1;
    tag = XmlTag{};
    if (i < s.size() && s[i] == '/') {
      tag.closing = true;
      ++i;
    }
    auto is_name = [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
    };
    auto skip_ws = [&]() {
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    };
    const size_t nb = i;
    while (i < s.size() && is_name(s[i])) ++i;
    if (i == nb) bad(path, "malformed XML near byte " + std::to_string(lt));
    tag.name = std::string(s.substr(nb, i - nb));
    for (;;) {
      skip_ws();
      if (i >= s.size()) bad(path, "unterminated XML tag <" + tag.name + ">");
      if (s[i] == '>') {
        tag.end = i + 1;
        break;
      }
      if (s[i] == '/' && i + 1 < s.size() && s[i + 1] == '>') {
        tag.self_closing = true;
        tag.end = i + 2;
        break;
      }
      const size_t ab = i;
      while (i < s.size() && is_name(s[i])) ++i;
      if (i == ab) bad(path, "malformed XML attribute in <" + tag.name + ">");
      std::string key(s.substr(ab, i - ab));
      skip_ws();
      if (i >= s.size() || s[i] != '=') bad(path, "malformed XML attribute '" + key + "' in <" + tag.name + ">");
      ++i;
      skip_ws();
      if (i >= s.size() || (s[i] != '"' && s[i] != '\'')) bad(path, "unquoted XML attribute '" + key + "'");
      const char q = s[i++];
      const size_t ve = s.find(q, i);
      if (ve == std::string_view::npos) bad(path, "unterminated XML attribute '" + key + "'");
      tag.attrs[key] = std::string(s.substr(i, ve - i));
      i = ve + 1;
    }
    pos = tag.end;
    return true;
  }
}

struct InArray {
  std::string section, name, type, format;
  int components = 1;
  uint64_t offset = 0;
  size_t content_begin = 0, content_end = 0;  // inline text
};

size_t type_size(const std::string& t) {
  if (t == "Int8" || t == "UInt8") return 1;
  if (t == "Int16" || t == "UInt16") return 2;
  if (t == "Int32" || t == "UInt32" || t == "Float32") return 4;
  if (t == "Int64" || t == "UInt64" || t == "Float64") return 8;
  return 0;
}

struct Ctx {
  std::string path;
  std::string_view text;
  bool header64 = false;
  bool zlib = false;
  bool swap = false;
  bool appended_raw = true;
  size_t appended_begin = std::string::npos;  // byte after '_'
  size_t appended_end = 0;
  std::vector<uint64_t> appended_offsets;     // sorted, for base64 appended spans
};

// Reads an unsigned header word from bytes.
uint64_t get_word(const Ctx& c, const uint8_t* p) {
  uint8_t b[8] = {};
  const size_t n = c.header64 ? 8 : 4;
  std::memcpy(b, p, n);
  if (c.swap) std::reverse(b, b + n);
  if (c.header64) {
    uint64_t v;
    std::memcpy(&v, b, 8);
    return v;
  }
  uint32_t v;
  std::memcpy(&v, b, 4);
  return v;
}

// A data array's bytes: a view into the file, or decoded/inflated bytes it owns.
struct Payload {
  std::vector<uint8_t> owned;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

// Given the bytes that start with a data array's header, returns its payload (a view into `p` when
// uncompressed, so `p` must outlive the result).
Payload unpack(const Ctx& c, const InArray& a, const uint8_t* p, size_t avail) {
  const size_t hw = c.header64 ? 8 : 4;
  const std::string who = "DataArray '" + a.name + "'";
  if (!c.zlib) {
    if (avail < hw) bad(c.path, who + ": truncated header");
    const uint64_t n = get_word(c, p);
    if (n > avail - hw) bad(c.path, who + " claims " + std::to_string(n) + " bytes, but only " +
                                        std::to_string(avail - hw) + " are present");
    return Payload{{}, p + hw, size_t(n)};
  }
  if (avail < 3 * hw) bad(c.path, who + ": truncated compression header");
  const uint64_t nblocks = get_word(c, p), block = get_word(c, p + hw), last = get_word(c, p + 2 * hw);
  if (nblocks > (avail - 3 * hw) / hw) bad(c.path, who + ": compression header claims " + std::to_string(nblocks) + " blocks");
  const uint8_t* sizes = p + 3 * hw;
  size_t pos = 3 * hw + size_t(nblocks) * hw;
  uint64_t total_c = 0;
  for (uint64_t b = 0; b < nblocks; ++b) {
    const uint64_t cs = get_word(c, sizes + b * hw);
    if (cs > avail) bad(c.path, who + ": compressed block " + std::to_string(b) + " runs past the end of the data");
    total_c += cs;
  }
  if (total_c > avail - pos) bad(c.path, who + ": compressed blocks run past the end of the data");
  std::vector<uint8_t> out;
  for (uint64_t b = 0; b < nblocks; ++b) {
    const uint64_t cs = get_word(c, sizes + b * hw);
    const uint64_t us = (b + 1 == nblocks && last != 0) ? last : block;
    // zlib cannot expand more than ~1032:1; anything more is corrupt and must not be allocated.
    if (us > cs * 1100 + 1024 || us > (uint64_t(1) << 40)) bad(c.path, who + ": implausible block size " + std::to_string(us));
    const size_t at = out.size();
    out.resize(at + size_t(us));
    uLongf dest = uLongf(us);
    const int rc = uncompress(out.data() + at, &dest, p + pos, uLong(cs));
    if (rc != Z_OK || dest != us) bad(c.path, who + ": corrupt zlib data (block " + std::to_string(b) + ")");
    pos += size_t(cs);
  }
  Payload r;
  r.owned = std::move(out);
  r.data = r.owned.data();
  r.size = r.owned.size();
  return r;
}

// The array's values converted to T (double or int64_t); `expect` values required.
template <class T>
std::vector<T> load(const Ctx& c, const InArray& a, uint64_t expect) {
  std::vector<T> v;
  const std::string who = "DataArray '" + a.name + "'";
  if (a.format == "ascii") {
    Tokenizer t(c.path, c.text.substr(a.content_begin, a.content_end - a.content_begin));
    if (expect > t.remaining() / 2 + 1) bad(c.path, who + " is too short for " + std::to_string(expect) + " values");
    v.reserve(size_t(expect));
    const bool is_float = a.type.rfind("Float", 0) == 0;
    for (uint64_t i = 0; i < expect; ++i) {
      if (t.at_end()) bad(c.path, who + " has " + std::to_string(i) + " values, expected " + std::to_string(expect));
      if constexpr (std::is_same_v<T, double>) {
        v.push_back(t.real("a value"));
      } else {
        if (is_float) bad(c.path, who + ": expected integers, the array is " + a.type);
        v.push_back(t.integer("an integer"));
      }
    }
    return v;
  }
  const size_t es = type_size(a.type);
  if (es == 0) bad(c.path, who + ": unsupported type '" + a.type + "'");
  Payload payload;
  std::vector<uint8_t> bytes;  // decoded base64, which the payload may view
  if (a.format == "binary") {
    if (!base64_decode(c.text.substr(a.content_begin, a.content_end - a.content_begin), bytes))
      bad(c.path, who + ": invalid base64 data");
    payload = unpack(c, a, bytes.data(), bytes.size());
  } else if (a.format == "appended") {
    if (c.appended_begin == std::string::npos) bad(c.path, who + " is appended, but there is no <AppendedData>");
    const size_t span = c.appended_end - c.appended_begin;
    if (a.offset > span) bad(c.path, who + ": offset " + std::to_string(a.offset) + " is past the appended data");
    const size_t at = c.appended_begin + size_t(a.offset);
    if (c.appended_raw) {
      payload = unpack(c, a, reinterpret_cast<const uint8_t*>(c.text.data()) + at, c.appended_end - at);
    } else {
      const auto it = std::upper_bound(c.appended_offsets.begin(), c.appended_offsets.end(), a.offset);
      const size_t stop = it == c.appended_offsets.end() ? c.appended_end : c.appended_begin + size_t(*it);
      if (!base64_decode(c.text.substr(at, stop - at), bytes)) bad(c.path, who + ": invalid base64 data");
      payload = unpack(c, a, bytes.data(), bytes.size());
    }
  } else {
    bad(c.path, who + ": unknown format '" + a.format + "'");
  }
  if (payload.size != expect * es)
    bad(c.path, who + " holds " + std::to_string(payload.size / es) + " values, expected " + std::to_string(expect));
  v.resize(size_t(expect));
  const bool is_float = a.type == "Float64" || a.type == "Float32";
  if constexpr (!std::is_same_v<T, double>) {
    if (is_float) bad(c.path, who + ": expected integers, the array is " + a.type);
  }
  // One loop per source type; values are copied out with memcpy (the payload has no alignment).
  auto convert = [&](auto tag) {
    using S = decltype(tag);
    const uint8_t* src = payload.data;
    for (size_t i = 0; i < size_t(expect); ++i, src += sizeof(S)) {
      uint8_t b[sizeof(S)];
      std::memcpy(b, src, sizeof(S));
      if (c.swap) std::reverse(b, b + sizeof(S));
      S x;
      std::memcpy(&x, b, sizeof(S));
      if constexpr (std::is_same_v<S, uint64_t>) {
        v[i] = T(x > uint64_t(INT64_MAX) ? INT64_MAX : int64_t(x));
      } else {
        v[i] = T(x);
      }
    }
  };
  const std::string& t = a.type;
  if (t == "Float64") convert(double{});
  else if (t == "Float32") convert(float{});
  else if (t == "Int8") convert(int8_t{});
  else if (t == "UInt8") convert(uint8_t{});
  else if (t == "Int16") convert(int16_t{});
  else if (t == "UInt16") convert(uint16_t{});
  else if (t == "Int32") convert(int32_t{});
  else if (t == "UInt32") convert(uint32_t{});
  else if (t == "Int64") convert(int64_t{});
  else convert(uint64_t{});
  return v;
}

}  // namespace

Mesh read_vtu(const std::string& path) {
  const FileBytes file = read_whole_file(path);
  const std::string_view text = file.view();
  Ctx c;
  c.path = path;
  c.text = text;
  size_t pos = 0;
  XmlTag tag;
  bool have_file = false, have_piece = false, in_piece = false, have_file_end = false;
  std::string section;
  uint64_t npoints = 0, ncells = 0;
  std::vector<InArray> arrays;
  auto attr = [&](const XmlTag& t, const char* k) -> std::optional<std::string> {
    const auto it = t.attrs.find(k);
    if (it == t.attrs.end()) return std::nullopt;
    return it->second;
  };
  auto parse_u64 = [&](const std::string& s, const std::string& what) {
    uint64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) bad(path, "bad " + what + " '" + s.substr(0, 40) + "'");
    return v;
  };
  while (next_tag(path, text, pos, tag)) {
    if (tag.name == "VTKFile" && tag.closing) {
      have_file_end = true;
    } else if (tag.name == "VTKFile") {
      have_file = true;
      if (attr(tag, "type").value_or("") != "UnstructuredGrid")
        bad(path, "not a VTK UnstructuredGrid file (type '" + attr(tag, "type").value_or("") + "')");
      const std::string bo = attr(tag, "byte_order").value_or("LittleEndian");
      if (bo != "LittleEndian" && bo != "BigEndian") bad(path, "unknown byte_order '" + bo + "'");
      c.swap = bo == "BigEndian";
      const std::string ht = attr(tag, "header_type").value_or("UInt32");
      if (ht != "UInt32" && ht != "UInt64") bad(path, "unsupported header_type '" + ht + "'");
      c.header64 = ht == "UInt64";
      if (const auto comp = attr(tag, "compressor")) {
        if (*comp == "vtkZLibDataCompressor")
          c.zlib = true;
        else if (!comp->empty())
          bad(path, "unsupported compressor '" + *comp + "' (only vtkZLibDataCompressor)");
      }
    } else if (tag.name == "Piece") {
      if (tag.closing) {
        in_piece = false;
        continue;
      }
      if (have_piece) bad(path, "more than one Piece is not supported");
      have_piece = true;
      in_piece = !tag.self_closing;
      npoints = parse_u64(attr(tag, "NumberOfPoints").value_or(""), "NumberOfPoints");
      ncells = parse_u64(attr(tag, "NumberOfCells").value_or(""), "NumberOfCells");
    } else if (tag.name == "Points" || tag.name == "Cells" || tag.name == "CellData" || tag.name == "PointData" ||
               tag.name == "FieldData") {
      section = tag.closing || tag.self_closing ? "" : tag.name;
    } else if (tag.name == "DataArray" && !tag.closing) {
      InArray a;
      a.section = section;
      a.name = attr(tag, "Name").value_or("");
      a.type = attr(tag, "type").value_or("");
      a.format = attr(tag, "format").value_or("ascii");
      a.components = int(parse_u64(attr(tag, "NumberOfComponents").value_or("1"), "NumberOfComponents"));
      if (a.format == "appended") a.offset = parse_u64(attr(tag, "offset").value_or(""), "offset");
      if (!tag.self_closing) {
        a.content_begin = tag.end;
        const size_t lt = text.find('<', tag.end);
        if (lt == std::string::npos) bad(path, "unterminated DataArray '" + a.name + "'");
        a.content_end = lt;
        pos = lt;
        // Skip child elements (VTK writes <InformationKey> after the values) up to </DataArray>.
        for (;;) {
          if (!next_tag(path, text, pos, tag)) bad(path, "DataArray '" + a.name + "' is not closed");
          if (tag.name == "DataArray") {
            if (!tag.closing) bad(path, "DataArray '" + a.name + "' is not closed");
            break;
          }
        }
      }
      if (in_piece) arrays.push_back(a);
    } else if (tag.name == "AppendedData" && !tag.closing) {
      const std::string enc = attr(tag, "encoding").value_or("raw");
      if (enc != "raw" && enc != "base64") bad(path, "unknown AppendedData encoding '" + enc + "'");
      c.appended_raw = enc == "raw";
      const size_t us = text.find('_', tag.end);
      if (us == std::string::npos) bad(path, "AppendedData without its '_' marker");
      c.appended_begin = us + 1;
      // The data runs to the closing tag; raw data may contain anything, so search from the end.
      const size_t close = text.rfind("</AppendedData>");
      c.appended_end = (close == std::string::npos || close < c.appended_begin) ? text.size() : close;
      const size_t file_end = text.rfind("</VTKFile>");
      have_file_end = file_end != std::string::npos && file_end >= c.appended_end;
      break;
    }
  }
  if (!have_file) bad(path, "not a VTK XML file (no <VTKFile>)");
  if (!have_piece) bad(path, "no <Piece> in the UnstructuredGrid");
  if (!have_file_end) bad(path, "no closing </VTKFile> (truncated file?)");
  for (const auto& a : arrays)
    if (a.format == "appended") c.appended_offsets.push_back(a.offset);
  std::sort(c.appended_offsets.begin(), c.appended_offsets.end());

  auto find = [&](const std::string& sec, const std::string& name, bool any_name) -> const InArray* {
    for (const auto& a : arrays)
      if (a.section == sec && (a.name == name || any_name)) return &a;
    return nullptr;
  };
  // The file size bounds every count: each value takes at least one byte (ascii: two).
  const uint64_t limit = text.size();
  if (npoints > limit || ncells > limit) bad(path, "NumberOfPoints/NumberOfCells exceed what the file can hold");

  Mesh m;
  const InArray* pts = find("Points", "", true);
  if (npoints > 0 && !pts) bad(path, "no Points DataArray");
  if (pts) {
    if (pts->components != 3) bad(path, "Points must have 3 components, not " + std::to_string(pts->components));
    const auto xyz = load<double>(c, *pts, npoints * 3);
    m.x.resize(size_t(npoints));
    m.y.resize(size_t(npoints));
    m.z.resize(size_t(npoints));
    for (size_t i = 0; i < size_t(npoints); ++i) {
      m.x[i] = xyz[3 * i];
      m.y[i] = xyz[3 * i + 1];
      m.z[i] = xyz[3 * i + 2];
    }
  }
  if (ncells == 0) return m;
  const InArray* conn_a = find("Cells", "connectivity", false);
  const InArray* off_a = find("Cells", "offsets", false);
  const InArray* type_a = find("Cells", "types", false);
  if (!conn_a || !off_a || !type_a) bad(path, "Cells need connectivity, offsets and types arrays");
  const auto offsets = load<int64_t>(c, *off_a, ncells);
  const auto types = load<int64_t>(c, *type_a, ncells);
  const int64_t nconn = offsets.back();
  if (nconn < 0 || uint64_t(nconn) > limit) bad(path, "the last cell offset " + std::to_string(nconn) + " is impossible");
  const auto conn = load<int64_t>(c, *conn_a, uint64_t(nconn));

  auto cell_values = [&](std::initializer_list<const char*> names) -> std::vector<int64_t> {
    for (const char* n : names)
      if (const InArray* a = find("CellData", n, false)) return load<int64_t>(c, *a, ncells);
    return {};
  };
  const auto region = cell_values({"region", "gmsh:physical", "medit:ref"});
  const auto tagv = cell_values({"tag", "gmsh:physical", "medit:ref"});
  const auto label_a = cell_values({"label_a"}), label_b = cell_values({"label_b"});
  const bool pairs = !label_a.empty() && !label_b.empty();
  auto to32 = [&](const std::vector<int64_t>& v, size_t i, const char* what) -> int32_t {
    if (v.empty()) return 0;
    if (v[i] < INT32_MIN || v[i] > INT32_MAX) bad(path, std::string(what) + " of cell " + std::to_string(i) + " is out of range");
    return int32_t(v[i]);
  };
  size_t per_type[4] = {0, 0, 0, 0};
  for (const int64_t t : types) per_type[t == 10 ? 0 : t == 12 ? 1 : t == 5 ? 2 : 3] += (t == 10 || t == 12 || t == 5 || t == 9);
  m.tets.reserve(4 * per_type[0]);
  m.hexes.reserve(8 * per_type[1]);
  m.tris.reserve(3 * per_type[2]);
  m.quads.reserve(4 * per_type[3]);
  m.tet_region.reserve(per_type[0]);
  m.hex_region.reserve(per_type[1]);
  m.tri_tag.reserve(per_type[2]);
  m.quad_tag.reserve(per_type[3]);
  int64_t prev = 0;
  const size_t nv = m.num_vertices();
  for (size_t i = 0; i < size_t(ncells); ++i) {
    const int64_t end = offsets[i];
    if (end < prev || end > nconn) bad(path, "cell offsets are not increasing at cell " + std::to_string(i));
    const int64_t count = end - prev;
    std::vector<uint32_t>* dst = nullptr;
    std::vector<int32_t>* dval = nullptr;
    int64_t want = 0;
    switch (types[i]) {
      case 10: dst = &m.tets; dval = &m.tet_region; want = 4; break;
      case 12: dst = &m.hexes; dval = &m.hex_region; want = 8; break;
      case 5: dst = &m.tris; dval = &m.tri_tag; want = 3; break;
      case 9: dst = &m.quads; dval = &m.quad_tag; want = 4; break;
      case 1: case 2: case 3: case 4: break;  // vertices and lines: not part of a Mesh
      default:
        bad(path, "cell " + std::to_string(i) + " has VTK type " + std::to_string(types[i]) +
                      ", which ivmesh does not read (tet 10, hex 12, triangle 5, quad 9)");
    }
    if (dst) {
      if (count != want)
        bad(path, "cell " + std::to_string(i) + " of VTK type " + std::to_string(types[i]) + " has " +
                      std::to_string(count) + " vertices, expected " + std::to_string(want));
      for (int64_t k = prev; k < end; ++k) {
        const int64_t v = conn[size_t(k)];
        if (v < 0 || uint64_t(v) >= nv) throw_bad_vertex(path, i, v, nv);
        dst->push_back(uint32_t(v));
      }
      const bool volume = types[i] == 10 || types[i] == 12;
      dval->push_back(volume ? to32(region, i, "region") : to32(tagv, i, "tag"));
      if (pairs && types[i] == 5)
        m.tri_labels.insert(m.tri_labels.end(), {to32(label_a, i, "label_a"), to32(label_b, i, "label_b")});
    }
    prev = end;
  }
  return m;
}

}  // namespace ivmesh::detail
