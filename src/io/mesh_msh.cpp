// Gmsh MSH 4.1 ASCII.
// Writer: regions become 3D physical groups named "region_N", boundary tags 2D physical groups
// "iso1", "iso2", "outer", "volume_edge" (other tag values "tag_N"); one volume entity per region
// and one surface entity per tag, each carrying its physical group. Physical tags equal the region
// or tag value when all values are positive, else they are shifted to start at 1 (the names keep
// the true value). All nodes sit in one block on the first entity. Element tags are the element's
// global index + 1 (tets, hexes, tris, quads in Mesh order), so the reader restores the order even
// though elements are grouped by entity. Gmsh's first-order tet and hex vertex orders equal VTK's.
// Reader: $MeshFormat 4.1 ASCII, $PhysicalNames, $Entities, $Nodes, $Elements; other sections and
// element types (points, lines, second order...) are skipped.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/mesh_io_detail.hpp"

namespace ivmesh::detail {

namespace {

std::string tag_name(int32_t t) {
  switch (t) {
    case 1: return "iso1";
    case 2: return "iso2";
    case 3: return "outer";
    case 4: return "volume_edge";
    default: return "tag_" + std::to_string(t);
  }
}

// Labels mode: each triangle's interface number (its pair's rank, from 1) and the sorted pairs.
struct Interfaces {
  std::vector<int32_t> number;
  std::vector<std::pair<int32_t, int32_t>> pairs;
};
Interfaces number_interfaces(const Mesh& m) {
  Interfaces in;
  const size_t nf = m.num_tris();
  auto pair_of = [&](size_t t) {
    return 2 * t + 1 < m.tri_labels.size() ? std::pair{m.tri_labels[2 * t], m.tri_labels[2 * t + 1]}
                                           : std::pair<int32_t, int32_t>{0, 0};
  };
  for (size_t t = 0; t < nf; ++t) in.pairs.push_back(pair_of(t));
  std::sort(in.pairs.begin(), in.pairs.end());
  in.pairs.erase(std::unique(in.pairs.begin(), in.pairs.end()), in.pairs.end());
  in.number.resize(nf);
  for (size_t t = 0; t < nf; ++t)
    in.number[t] = int32_t(std::lower_bound(in.pairs.begin(), in.pairs.end(), pair_of(t)) - in.pairs.begin()) + 1;
  return in;
}

struct Group {
  int dim;
  int32_t value;       // region id or boundary tag
  int64_t physical;    // physical tag
  int64_t entity;      // entity tag (1.. per dimension)
  double lo[3], hi[3];
};

// Sorted distinct values, and a shift making them all ≥ 1 as physical tags.
std::vector<int32_t> distinct(const std::vector<int32_t>& a, const std::vector<int32_t>& b, size_t na, size_t nb) {
  std::vector<int32_t> v;
  for (size_t i = 0; i < na; ++i) v.push_back(i < a.size() ? a[i] : 0);
  for (size_t i = 0; i < nb; ++i) v.push_back(i < b.size() ? b[i] : 0);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

void write_msh(const std::string& path, const Mesh& mesh) {
  const size_t nt = mesh.num_tets(), nh = mesh.num_hexes(), nf3 = mesh.num_tris(), nf4 = mesh.num_quads();
  const size_t nv = mesh.num_vertices();
  auto val = [](const std::vector<int32_t>& v, size_t i) { return i < v.size() ? v[i] : 0; };
  const bool labels = mesh.has_label_pairs();
  const Interfaces inter = labels ? number_interfaces(mesh) : Interfaces{};
  const std::vector<int32_t>& tri_value = labels ? inter.number : mesh.tri_tag;
  const auto regions = distinct(mesh.tet_region, mesh.hex_region, nt, nh);
  const auto tags = distinct(tri_value, mesh.quad_tag, nf3, nf4);
  std::vector<Group> vols, surfs;
  auto make = [](int dim, const std::vector<int32_t>& values, std::vector<Group>& out) {
    const int64_t shift = (!values.empty() && values.front() < 1) ? 1 - int64_t(values.front()) : 0;
    for (size_t i = 0; i < values.size(); ++i) {
      Group g{dim, values[i], int64_t(values[i]) + shift, int64_t(i + 1), {}, {}};
      for (int k = 0; k < 3; ++k) {
        g.lo[k] = std::numeric_limits<double>::infinity();
        g.hi[k] = -std::numeric_limits<double>::infinity();
      }
      out.push_back(g);
    }
  };
  make(3, regions, vols);
  make(2, tags, surfs);
  auto group_of = [](std::vector<Group>& gs, int32_t v) -> Group& {
    return *std::lower_bound(gs.begin(), gs.end(), v, [](const Group& g, int32_t x) { return g.value < x; });
  };
  auto grow = [&](Group& g, const uint32_t* c, size_t per) {
    for (size_t k = 0; k < per; ++k) {
      const uint32_t i = c[k];
      if (i >= nv) continue;
      const double p[3] = {mesh.x[i], mesh.y[i], mesh.z[i]};
      for (int d = 0; d < 3; ++d) {
        g.lo[d] = std::min(g.lo[d], p[d]);
        g.hi[d] = std::max(g.hi[d], p[d]);
      }
    }
  };
  for (size_t e = 0; e < nt; ++e) grow(group_of(vols, val(mesh.tet_region, e)), &mesh.tets[4 * e], 4);
  for (size_t e = 0; e < nh; ++e) grow(group_of(vols, val(mesh.hex_region, e)), &mesh.hexes[8 * e], 8);
  for (size_t e = 0; e < nf3; ++e) grow(group_of(surfs, val(tri_value, e)), &mesh.tris[3 * e], 3);
  for (size_t e = 0; e < nf4; ++e) grow(group_of(surfs, val(mesh.quad_tag, e)), &mesh.quads[4 * e], 4);
  // A mesh without elements still needs an entity to hang its nodes on.
  const bool bare = vols.empty() && surfs.empty() && nv > 0;

  AtomicFile file(path);
  OutBuf o(file.stream());
  o.put("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
  o.put("$PhysicalNames\n").num(uint64_t(vols.size() + surfs.size())).put('\n');
  auto surf_name = [&](int32_t v) {
    if (!labels || v < 1 || size_t(v) > inter.pairs.size()) return tag_name(v);
    const auto& p = inter.pairs[size_t(v) - 1];
    return "interface_" + std::to_string(p.first) + "_" + std::to_string(p.second);
  };
  for (const auto& g : surfs) o.put("2 ").num(g.physical).put(" \"").put(surf_name(g.value)).put("\"\n");
  for (const auto& g : vols)
    o.put("3 ").num(g.physical).put(labels ? " \"label_" : " \"region_").num(g.value).put("\"\n");
  o.put("$EndPhysicalNames\n");

  auto box = [&](const Group& g) {
    for (int d = 0; d < 3; ++d) o.put(' ').num(std::isfinite(g.lo[d]) ? g.lo[d] : 0.0);
    for (int d = 0; d < 3; ++d) o.put(' ').num(std::isfinite(g.hi[d]) ? g.hi[d] : 0.0);
  };
  o.put("$Entities\n0 0 ").num(uint64_t(surfs.size())).put(' ').num(uint64_t(bare ? 1 : vols.size())).put('\n');
  for (const auto& g : surfs) {
    o.num(g.entity);
    box(g);
    o.put(" 1 ").num(g.physical).put(" 0\n");
  }
  for (const auto& g : vols) {
    o.num(g.entity);
    box(g);
    o.put(" 1 ").num(g.physical).put(" 0\n");
  }
  if (bare) o.put("1 0 0 0 0 0 0 0 0\n");
  o.put("$EndEntities\n");

  o.put("$Nodes\n");
  if (nv == 0) {
    o.put("0 0 0 0\n");
  } else {
    const int entity_dim = (vols.empty() && !surfs.empty()) ? 2 : 3;
    o.put("1 ").num(uint64_t(nv)).put(" 1 ").num(uint64_t(nv)).put('\n');
    o.num(entity_dim).put(" 1 0 ").num(uint64_t(nv)).put('\n');
    for (size_t i = 0; i < nv; ++i) o.num(uint64_t(i + 1)).put('\n');
    for (size_t i = 0; i < nv; ++i) o.num(mesh.x[i]).put(' ').num(mesh.y[i]).put(' ').num(mesh.z[i]).put('\n');
  }
  o.put("$EndNodes\n");

  // Element blocks: per entity, one block per element type present.
  struct Block {
    int dim;
    int64_t entity;
    int type;
    size_t per;
    const std::vector<uint32_t>* conn;
    const std::vector<int32_t>* val;
    int32_t value;
    uint64_t tag_base;  // global index offset
  };
  std::vector<Block> blocks;
  std::vector<size_t> block_count;
  const uint64_t base_tet = 1, base_hex = base_tet + nt, base_tri = base_hex + nh, base_quad = base_tri + nf3;
  for (const auto& g : vols) {
    blocks.push_back({3, g.entity, 4, 4, &mesh.tets, &mesh.tet_region, g.value, base_tet});
    blocks.push_back({3, g.entity, 5, 8, &mesh.hexes, &mesh.hex_region, g.value, base_hex});
  }
  for (const auto& g : surfs) {
    blocks.push_back({2, g.entity, 2, 3, &mesh.tris, &tri_value, g.value, base_tri});
    blocks.push_back({2, g.entity, 3, 4, &mesh.quads, &mesh.quad_tag, g.value, base_quad});
  }
  size_t nblocks = 0;
  for (const auto& b : blocks) {
    size_t n = 0;
    const size_t ne = b.conn->size() / b.per;
    for (size_t e = 0; e < ne; ++e) n += val(*b.val, e) == b.value;
    block_count.push_back(n);
    nblocks += n > 0;
  }
  const uint64_t total = nt + nh + nf3 + nf4;
  o.put("$Elements\n").num(uint64_t(nblocks)).put(' ').num(total).put(' ');
  o.num(uint64_t(total ? 1 : 0)).put(' ').num(total).put('\n');
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    const auto& b = blocks[bi];
    if (block_count[bi] == 0) continue;
    o.num(b.dim).put(' ').num(b.entity).put(' ').num(b.type).put(' ').num(uint64_t(block_count[bi])).put('\n');
    const size_t ne = b.conn->size() / b.per;
    for (size_t e = 0; e < ne; ++e) {
      if (val(*b.val, e) != b.value) continue;
      o.num(b.tag_base + e);
      for (size_t k = 0; k < b.per; ++k) o.put(' ').num(uint64_t((*b.conn)[e * b.per + k]) + 1);
      o.put('\n');
    }
  }
  o.put("$EndElements\n");
  o.flush();
  file.commit();
}

namespace {

// "interface_A_B" (labels mode) into its pair.
bool decode_interface(const std::string& name, std::pair<int32_t, int32_t>& p) {
  if (name.rfind("interface_", 0) != 0) return false;
  const char* b = name.data() + 10;
  const char* e = name.data() + name.size();
  int32_t a = 0, c = 0;
  auto r = std::from_chars(b, e, a);
  if (r.ec != std::errc() || r.ptr == e || *r.ptr != '_') return false;
  r = std::from_chars(r.ptr + 1, e, c);
  if (r.ec != std::errc() || r.ptr != e) return false;
  p = {a, c};
  return true;
}

// Decodes a physical group name back into the value it stands for, if it is one of ivmesh's.
bool decode_name(int dim, const std::string& name, int32_t& value) {
  auto number = [&](const std::string& s) {
    if (s.empty()) return false;
    int64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < INT32_MIN || v > INT32_MAX) return false;
    value = int32_t(v);
    return true;
  };
  if (dim == 3 && name.rfind("region_", 0) == 0) return number(name.substr(7));
  if (dim == 3 && name.rfind("label_", 0) == 0) return number(name.substr(6));
  if (dim == 2) {
    if (name == "iso1") return value = 1, true;
    if (name == "iso2") return value = 2, true;
    if (name == "outer") return value = 3, true;
    if (name == "volume_edge") return value = 4, true;
    if (name.rfind("tag_", 0) == 0) return number(name.substr(4));
  }
  return false;
}

struct ElemRec {
  uint64_t tag;
  int32_t value;
  size_t first;  // offset into the raw connectivity (file node tags)
  bool has_pair;
  std::pair<int32_t, int32_t> pair;  // labels mode: the triangle's interface_A_B
};

}  // namespace

Mesh read_msh(const std::string& path) {
  const FileBytes file = read_whole_file(path);
  const std::string_view text = file.view();
  Tokenizer t(path, text);
  Mesh m;
  if (t.at_end() || t.peek() != "$MeshFormat") throw input_error(path + ": not a Gmsh MSH file (no $MeshFormat)");
  t.next("$MeshFormat");
  const auto version = t.next("the format version");
  const int64_t file_type = t.integer("the file type");
  t.integer("the data size");
  if (version != "4.1")
    t.fail("MSH version " + std::string(version.substr(0, 20)) + " is not supported (only 4.1 ASCII)");
  if (file_type != 0) t.fail("binary MSH is not supported (only 4.1 ASCII)");
  if (t.next("$EndMeshFormat") != "$EndMeshFormat") t.fail("expected $EndMeshFormat");

  std::map<std::pair<int, int64_t>, std::string> names;          // (dim, physical) -> name
  std::map<std::pair<int, int64_t>, int64_t> entity_physical;    // (dim, entity) -> first physical
  std::vector<std::pair<uint64_t, size_t>> node_index;           // (node tag, position)
  std::vector<ElemRec> recs[4];                                  // tet, hex, tri, quad
  std::vector<uint64_t> raw[4];                                  // file node tags
  bool have_nodes = false, have_elements = false;
  static const size_t kPer[4] = {4, 8, 3, 4};

  auto expect_end = [&](const char* end) {
    if (t.next(end) != end) t.fail(std::string("expected ") + end);
  };
  while (!t.at_end()) {
    const std::string section(t.next("a section"));
    if (section == "$PhysicalNames") {
      const size_t n = t.count("physical name count", 6);
      for (size_t i = 0; i < n; ++i) {
        const int64_t dim = t.integer("a physical dimension");
        const int64_t tag = t.integer("a physical tag");
        std::string name(t.rest_of_line());
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
        names[{int(dim), tag}] = name;
      }
      expect_end("$EndPhysicalNames");
    } else if (section == "$Entities") {
      size_t counts[4];
      for (auto& c : counts) c = t.count("an entity count", 8);
      for (int dim = 0; dim < 4; ++dim) {
        for (size_t i = 0; i < counts[dim]; ++i) {
          const int64_t tag = t.integer("an entity tag");
          for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) t.real("an entity bounding box");
          const size_t np = t.count("a physical tag count", 2);
          for (size_t k = 0; k < np; ++k) {
            const int64_t p = t.integer("a physical tag");
            if (k == 0) entity_physical[{dim, tag}] = p;
          }
          if (dim > 0) {
            const size_t nb = t.count("a bounding entity count", 2);
            for (size_t k = 0; k < nb; ++k) t.integer("a bounding entity");
          }
        }
      }
      expect_end("$EndEntities");
    } else if (section == "$Nodes") {
      if (have_nodes) t.fail("a second $Nodes section");
      have_nodes = true;
      const size_t nblocks = t.count("node block count", 8);
      const size_t nnodes = t.count("node count", 8);
      t.integer("the minimum node tag");
      t.integer("the maximum node tag");
      m.x.reserve(nnodes);
      m.y.reserve(nnodes);
      m.z.reserve(nnodes);
      node_index.reserve(nnodes);
      for (size_t b = 0; b < nblocks; ++b) {
        const int64_t dim = t.integer("an entity dimension");
        t.integer("an entity tag");
        const int64_t parametric = t.integer("the parametric flag");
        const size_t n = t.count("a block's node count", 8);
        if (m.x.size() + n > nnodes) t.fail("node blocks hold more nodes than the header's " + std::to_string(nnodes));
        const size_t first = m.x.size();
        for (size_t i = 0; i < n; ++i) {
          const int64_t tag = t.integer("a node tag");
          if (tag < 1) t.fail("node tag " + std::to_string(tag) + " is not positive");
          node_index.push_back({uint64_t(tag), first + i});
        }
        const int extra = parametric ? int(std::clamp<int64_t>(dim, 0, 3)) % 3 : 0;
        for (size_t i = 0; i < n; ++i) {
          m.x.push_back(t.real("a coordinate"));
          m.y.push_back(t.real("a coordinate"));
          m.z.push_back(t.real("a coordinate"));
          for (int k = 0; k < extra; ++k) t.real("a parametric coordinate");
        }
      }
      if (m.x.size() != nnodes)
        t.fail("node blocks hold " + std::to_string(m.x.size()) + " nodes, the header says " + std::to_string(nnodes));
      expect_end("$EndNodes");
    } else if (section == "$Elements") {
      if (have_elements) t.fail("a second $Elements section");
      have_elements = true;
      const size_t nblocks = t.count("element block count", 8);
      t.count("element count", 4);
      t.integer("the minimum element tag");
      t.integer("the maximum element tag");
      for (size_t b = 0; b < nblocks; ++b) {
        const int64_t dim = t.integer("an entity dimension");
        const int64_t entity = t.integer("an entity tag");
        const int64_t type = t.integer("an element type");
        const size_t n = t.count("a block's element count", 4);
        int slot = -1;
        size_t per = 0;
        switch (type) {
          case 4: slot = 0; break;
          case 5: slot = 1; break;
          case 2: slot = 2; break;
          case 3: slot = 3; break;
          default: break;
        }
        if (slot >= 0) {
          per = kPer[slot];
        } else {
          // Other types: their node count, so the block can be skipped.
          static const std::map<int64_t, size_t> kNodes = {
              {1, 2}, {6, 6}, {7, 5}, {8, 3}, {9, 6}, {10, 9}, {11, 10}, {12, 27}, {13, 18}, {14, 14},
              {15, 1}, {16, 8}, {17, 20}, {18, 15}, {19, 13}, {20, 9}, {21, 10}, {26, 4}, {27, 5}, {28, 6},
              {29, 20}, {36, 16}, {37, 25}, {92, 64}, {93, 125}};
          const auto it = kNodes.find(type);
          if (it == kNodes.end()) t.fail("unknown element type " + std::to_string(type));
          per = it->second;
        }
        int32_t value = 0;
        bool has_pair = false;
        std::pair<int32_t, int32_t> pair{0, 0};
        if (slot >= 0) {
          const auto ep = entity_physical.find({int(dim), entity});
          if (ep != entity_physical.end()) {
            const auto nm = names.find({int(dim), ep->second});
            int32_t decoded = 0;
            if (nm != names.end() && dim == 2 && decode_interface(nm->second, pair))
              has_pair = slot == 2;
            if (nm != names.end() && decode_name(int(dim), nm->second, decoded))
              value = decoded;
            else if (ep->second >= INT32_MIN && ep->second <= INT32_MAX)
              value = int32_t(ep->second);
          }
        }
        if (slot >= 0) {
          recs[slot].reserve(recs[slot].size() + n);
          raw[slot].reserve(raw[slot].size() + n * per);
        }
        for (size_t e = 0; e < n; ++e) {
          const int64_t tag = t.integer("an element tag");
          if (tag < 1) t.fail("element tag " + std::to_string(tag) + " is not positive");
          if (slot >= 0) recs[slot].push_back({uint64_t(tag), value, raw[slot].size(), has_pair, pair});
          for (size_t k = 0; k < per; ++k) {
            const int64_t v = t.integer("a node tag");
            if (slot >= 0) {
              if (v < 1) throw_bad_vertex(path, uint64_t(tag), v, m.num_vertices());
              raw[slot].push_back(uint64_t(v));
            }
          }
        }
      }
      expect_end("$EndElements");
    } else {
      // Skip an unknown section ($Comments, $NodeData, $Periodic, ...).
      if (section.empty() || section[0] != '$') t.fail("expected a section, found '" + section.substr(0, 40) + "'");
      const std::string end = "$End" + section.substr(1);
      for (;;) {
        const auto tok = t.next(end.c_str());
        if (tok == end) break;
      }
    }
  }
  if (!have_nodes) throw input_error(path + ": no $Nodes section");
  if (!have_elements) throw input_error(path + ": no $Elements section (truncated file?)");

  // Node tags -> positions.
  std::sort(node_index.begin(), node_index.end());
  for (size_t i = 1; i < node_index.size(); ++i)
    if (node_index[i].first == node_index[i - 1].first)
      throw input_error(path + ": node tag " + std::to_string(node_index[i].first) + " appears twice");
  // Dense tag -> position table when the tags are compact (the usual case), else binary search.
  std::vector<int64_t> dense;
  const uint64_t max_tag = node_index.empty() ? 0 : node_index.back().first;
  if (max_tag <= 2 * uint64_t(node_index.size()) + 1024) {
    dense.assign(size_t(max_tag) + 1, -1);
    for (const auto& [tag, at] : node_index) dense[size_t(tag)] = int64_t(at);
  }
  auto lookup = [&](uint64_t tag) -> int64_t {
    if (!dense.empty() || node_index.empty()) return tag < dense.size() ? dense[size_t(tag)] : -1;
    const auto it = std::lower_bound(node_index.begin(), node_index.end(), std::pair<uint64_t, size_t>{tag, 0});
    if (it == node_index.end() || it->first != tag) return -1;
    return int64_t(it->second);
  };
  std::vector<uint32_t>* conns[4] = {&m.tets, &m.hexes, &m.tris, &m.quads};
  std::vector<int32_t>* vals[4] = {&m.tet_region, &m.hex_region, &m.tri_tag, &m.quad_tag};
  for (int s = 0; s < 4; ++s) {
    auto& r = recs[s];
    std::stable_sort(r.begin(), r.end(), [](const ElemRec& a, const ElemRec& b) { return a.tag < b.tag; });
    conns[s]->reserve(r.size() * kPer[s]);
    vals[s]->reserve(r.size());
    for (const auto& e : r) {
      for (size_t k = 0; k < kPer[s]; ++k) {
        const uint64_t ntag = raw[s][e.first + k];
        const int64_t idx = lookup(ntag);
        if (idx < 0) throw_bad_vertex(path, e.tag, int64_t(ntag), m.num_vertices(), "no node has that tag");
        conns[s]->push_back(uint32_t(idx));
      }
      vals[s]->push_back(e.value);
    }
  }
  // Label pairs only when every triangle carries one (a file of ivmesh's labels mode).
  const bool pairs = !recs[2].empty() &&
                     std::all_of(recs[2].begin(), recs[2].end(), [](const ElemRec& e) { return e.has_pair; });
  if (pairs)
    for (const auto& e : recs[2]) m.tri_labels.insert(m.tri_labels.end(), {e.pair.first, e.pair.second});
  return m;
}

}  // namespace ivmesh::detail
