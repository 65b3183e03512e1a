#include "octree/leaf_set.hpp"

#include <algorithm>
#include <string>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "octree/disk_test.hpp"

namespace ivmesh {
namespace {

// Local 3×3×3 coordinates (0..2 per axis, at half the leaf size) → slot 0..26.
inline int local_slot(int u, int v, int w) { return u + 3 * (v + 3 * w); }

// The leaves of `in` for which keep(leaf) holds, in their order; keep runs in parallel and must
// only read (the serial loops that act on the result are what change the leaf set).
template <class Keep>
std::vector<Leaf> filter_leaves(const std::vector<Leaf>& in, const Keep& keep) {
  const int slabs = in.size() < 4096 ? 1 : thread_count();
  std::vector<std::vector<Leaf>> part(static_cast<size_t>(slabs));
  parallel_slabs(in.size(), slabs, [&](int t, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i)
      if (keep(in[i])) part[size_t(t)].push_back(in[i]);
  });
  std::vector<Leaf> out;
  for (auto& p : part) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace

LeafSet::LeafSet(const FieldSampler& sampler, bool subdivide, size_t max_splits, std::vector<uint8_t>* coarse,
                 const PointStates* initial)
    : s_(sampler), states_(initial ? *initial : PointStates(sampler)) {
  for (int a = 0; a < 3; ++a) {
    nc_[a] = s_.ext(a) - 1;
    if ((nc_[a] + 1) * int64_t(kVoxel) * 2 > kMaxLatticeCoord * 2)
      throw input_error("volume too large for the lattice: at most 32765 samples per axis");
  }
  const size_t nvox = size_t(nc_[0] * nc_[1] * nc_[2]);
  std::vector<Leaf> coarse_list;  // the coarse leaves after balance, in the canonical order
  if (coarse) {
    if (coarse->size() != nvox) throw internal_error("leaf set: the coarse levels do not match the grid");
    voxel_level_ = std::move(*coarse);
    coarse_list = balance_coarse();
  } else {
    voxel_level_.assign(nvox, uint8_t(kDepth));
  }
  if (!subdivide) return;
  max_splits_ = max_splits ? max_splits : std::max(kMinSplitBudget, size_t(nc_[0] * nc_[1] * nc_[2]) / kVoxelsPerSplit);

  // Candidates: voxel cells with an in and an out corner, or corners on both sides of the interval.
  std::vector<Leaf> candidates = voxel_candidates();
  {  // and coarse leaves with corners in and out (their corners tested in parallel)
    const std::vector<Leaf> mixed = filter_leaves(coarse_list, [&](const Leaf& l) { return in_corners(l) % 8 != 0; });
    candidates.insert(candidates.end(), mixed.begin(), mixed.end());
  }
  // Rounds: test every candidate against the current leaf set, then split all that fail (with 2:1
  // balance), then retest what the splits touched. The fixed point does not depend on order.
  const size_t max_tests = candidates.size() + kTestsPerSplit * max_splits_;
  size_t tests = 0;
  while (!candidates.empty()) {
    if ((tests += candidates.size()) > max_tests) refuse_subdivision();
    const std::vector<Leaf> failing =
        filter_leaves(candidates, [&](const Leaf& c) { return !is_split(c) && needs_split(c); });
    if (failing.empty()) break;
    size_t below_voxel = 0;  // splits of voxel and sub-voxel leaves this round would make (at least)
    for (const Leaf& f : failing) below_voxel += f.level > 0 && f.level <= kDepth;
    if (split_list_.size() + below_voxel > max_splits_) refuse_subdivision();
    std::vector<Leaf> touched;
    for (const Leaf& f : failing) {
      if (f.level == 0) {
        tie_break(f, touched);
        continue;
      }
      split(f, touched);
    }
    std::sort(touched.begin(), touched.end(), [](const Leaf& a, const Leaf& b) { return leaf_key(a) < leaf_key(b); });
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    candidates.clear();
    // All of them: a leaf with uniform corners can still have a crossing on a split edge or face.
    for (const Leaf& t : touched)
      if (!is_split(t)) candidates.push_back(t);
  }
}

void LeafSet::refuse_subdivision() const {
  throw input_error("topology subdivision needs more than " + std::to_string(max_splits_) +
                    " sub-voxel cells: the surfaces are thinner than the field's detail (an interval too"
                    " narrow, noise, or label values, which jump across both isovalues at once); for a labelled"
                    " image use --mode labels (--labels N for one label); else widen the interval, smooth the"
                    " volume, or raise --max-splits");
}

std::vector<Leaf> LeafSet::voxel_candidates() const {
  const int slabs = thread_count();
  std::vector<std::vector<Leaf>> part(static_cast<size_t>(slabs));
  const uint8_t* st = s_.sample_states();
  const int64_t sx = s_.ext(0), sxy = s_.ext(0) * s_.ext(1);
  parallel_slabs(size_t(nc_[2]), slabs, [&](int t, size_t kb, size_t ke) {
    for (int64_t k = int64_t(kb); k < int64_t(ke); ++k)
      for (int64_t j = 0; j < nc_[1]; ++j) {
        const uint8_t* r[4] = {st + j * sx + k * sxy, st + (j + 1) * sx + k * sxy, st + j * sx + (k + 1) * sxy,
                               st + (j + 1) * sx + (k + 1) * sxy};
        for (int64_t i = 0; i < nc_[0]; ++i) {
          if (voxel_level_[vindex(i, j, k)] != kDepth) continue;  // inside a coarse leaf (below)
          // Bits of the states present among the 8 corners.
          unsigned seen = 0;
          for (int q = 0; q < 4; ++q) seen |= (1u << r[q][i]) | (1u << r[q][i + 1]);
          const bool in = seen & (1u << st_in), out = seen & ~(1u << st_in);
          if ((in && out) || ((seen & (1u << st_out1)) && (seen & (1u << st_out2))))
            part[size_t(t)].push_back(Leaf{int32_t(i * kVoxel), int32_t(j * kVoxel), int32_t(k * kVoxel), kDepth});
        }
      }
  });
  std::vector<Leaf> out;
  for (auto& p : part) out.insert(out.end(), p.begin(), p.end());
  return out;
}

void LeafSet::tie_break(const Leaf& f, std::vector<Leaf>& touched) {
  // Tie-breaks earlier in this round may have moved this cell's corners: it may be fine now.
  if (!needs_split(f)) return;
  if (++tie_breaks_ > kMaxTieBreaks) {
    const Vec3 p = lattice_to_index(f.corner());
    throw resource_error("topology subdivision did not converge " + std::to_string(kDepth) +
                         " levels below the voxel near index (" + std::to_string(int(p.x)) + ", " +
                         std::to_string(int(p.y)) + ", " + std::to_string(int(p.z)) +
                         "): the field has saddles at the isovalue; try a slightly different isovalue");
  }
  // Move one corner across its isovalue: among the corners not moved yet whose move makes this cell
  // manifold, the one nearest its isovalue (smallest |F − α|, ties by corner order); failing that,
  // the in corner nearest its isovalue goes out. A point goes out→in at most once and the fallback
  // only shrinks the in-set, so the rounds terminate (a free choice both ways can cycle).
  int best = -1, best_fixing = -1;
  double best_d = 1e300, best_fixing_d = 1e300;
  uint8_t best_state = 0, best_fixing_state = 0;
  for (int c = 0; c < 8; ++c) {
    const LPoint p{f.x + (c & 1), f.y + ((c >> 1) & 1), f.z + ((c >> 2) & 1)};
    double d;
    uint8_t st;
    if (states_.flip_candidate(p, false, d, st)) {
      states_.set_probe(p, st);
      const bool fixes = !needs_split(f);
      states_.clear_probe();
      if (fixes && d < best_fixing_d) best_fixing = c, best_fixing_d = d, best_fixing_state = st;
    }
    if (states_.state(p) == st_in && states_.flip_candidate(p, true, d, st) && d < best_d) best = c, best_d = d, best_state = st;
  }
  if (best_fixing >= 0) best = best_fixing, best_state = best_fixing_state;
  if (best < 0) throw internal_error("topology tie-break: a non-manifold finest cell without an in corner");
  const LPoint p{f.x + (best & 1), f.y + ((best >> 1) & 1), f.z + ((best >> 2) & 1)};
  // The move must keep every face and cell "interior" exactly when its corners are in, so the point
  // has to be a corner of every leaf that touches it: coarser leaves having it inside an edge, a
  // face or themselves are split first, and the cell is tried again in the next round.
  bool refined = false;
  for (int o = 0; o < 8; ++o) {
    const Leaf l = locate(2 * int64_t(p.x) + ((o & 1) ? 1 : -1), 2 * int64_t(p.y) + ((o & 2) ? 1 : -1),
                          2 * int64_t(p.z) + ((o & 4) ? 1 : -1));
    if (!l.valid() || l.level == 0) continue;
    const int32_t s = l.size();
    const bool corner = (p.x == l.x || p.x == l.x + s) && (p.y == l.y || p.y == l.y + s) && (p.z == l.z || p.z == l.z + s);
    if (!corner) {
      split(l, touched);
      refined = true;
    }
  }
  if (refined) {
    --tie_breaks_;
    touched.push_back(f);
    return;
  }
  states_.set(p, best_state);
  // Every leaf that has this point on its boundary must be tested again.
  for (int o = 0; o < 8; ++o) {
    const Leaf l = locate(2 * int64_t(p.x) + ((o & 1) ? 1 : -1), 2 * int64_t(p.y) + ((o & 2) ? 1 : -1),
                          2 * int64_t(p.z) + ((o & 4) ? 1 : -1));
    if (l.valid()) touched.push_back(l);
  }
}

bool LeafSet::is_split(const Leaf& l) const {
  if (l.level >= kDepth) return voxel_level_[vindex(l.x / kVoxel, l.y / kVoxel, l.z / kVoxel)] < l.level;
  return split_sub_.contains(leaf_key(l));
}

Leaf LeafSet::coarse_leaf(int64_t i, int64_t j, int64_t k, int level) const {
  const int m = level - kDepth;
  auto lo = [&](int64_t e) { return int32_t(((((e - 1) >> m) << m) + 1) * kVoxel); };
  return Leaf{lo(i), lo(j), lo(k), level};
}

void LeafSet::set_level(const Leaf& l, uint8_t level) {
  const int64_t i0 = l.x / kVoxel, j0 = l.y / kVoxel, k0 = l.z / kVoxel, n = std::max(1, l.size() / kVoxel);
  for (int64_t k = k0; k < k0 + n; ++k)
    for (int64_t j = j0; j < j0 + n; ++j) std::fill_n(&voxel_level_[vindex(i0, j, k)], n, level);
}

// Whether a voxel cell across a face or an edge of coarse leaf l (its shell, corners left out)
// holds a leaf more than one level finer. The shell is read in blocks of half the leaf's size,
// aligned as its children are: a block's first cell is at least that coarse exactly when one leaf
// (aligned to its size) holds the whole block, so one read per block (48) replaces one per shell
// cell (6n²), except for blocks the grid's edge cuts, which are read cell by cell.
bool LeafSet::coarse_unbalanced(const Leaf& l) const {
  const int64_t lo[3] = {l.x / kVoxel, l.y / kVoxel, l.z / kVoxel}, h = l.size() / kVoxel / 2;
  const int finest_ok = l.level - 1;
  for (int oz = -1; oz <= 2; ++oz)
    for (int oy = -1; oy <= 2; ++oy)
      for (int ox = -1; ox <= 2; ++ox) {
        const int off[3] = {ox, oy, oz};
        int outside = 0;
        for (int a = 0; a < 3; ++a) outside += off[a] == -1 || off[a] == 2;
        if (outside == 0 || outside == 3) continue;  // the leaf itself, or a corner block
        int64_t c0[3], c1[3];
        bool clipped = false, empty = false;
        for (int a = 0; a < 3; ++a) {
          c0[a] = lo[a] + off[a] * h, c1[a] = c0[a] + h;
          clipped |= c0[a] < 0 || c1[a] > nc_[a];
          c0[a] = std::max<int64_t>(c0[a], 0), c1[a] = std::min(c1[a], nc_[a]);
          empty |= c0[a] >= c1[a];
        }
        if (empty) continue;
        if (!clipped) {
          if (voxel_level_[vindex(c0[0], c0[1], c0[2])] < finest_ok) return true;
          continue;
        }
        for (int64_t k = c0[2]; k < c1[2]; ++k)
          for (int64_t j = c0[1]; j < c1[1]; ++j)
            for (int64_t i = c0[0]; i < c1[0]; ++i)
              if (voxel_level_[vindex(i, j, k)] < finest_ok) return true;
      }
  return false;
}

// 2:1 balance of the selected levels: a coarse leaf is split while a leaf more than one level finer
// touches it, worked through a list that starts with every coarse leaf and takes in each leaf a
// split makes (split() keeps the balance of the neighbours it touches). Only required splits are
// made, so the result is the unique coarsest balanced refinement, whatever the order.
std::vector<Leaf> LeafSet::balance_coarse() {
  std::vector<Leaf> all, touched, made;
  for_each_leaf([&](const Leaf& l) {
    if (l.level > kDepth + 1) all.push_back(l);
  });
  // A leaf balanced now stays balanced: split() keeps its neighbours balanced with the leaves it
  // makes. So only the leaves unbalanced in the selection start the list (tested in parallel).
  std::vector<Leaf> work = filter_leaves(all, [&](const Leaf& l) { return coarse_unbalanced(l); });
  while (!work.empty()) {
    const Leaf l = work.back();
    work.pop_back();
    // Still a leaf (a split since it was listed makes this point locate a child)?
    if (locate(2 * int64_t(l.x) + 1, 2 * int64_t(l.y) + 1, 2 * int64_t(l.z) + 1) != l) continue;
    if (!coarse_unbalanced(l)) continue;
    split(l, touched, &made);
    // New leaves only: a neighbour left whole is no coarser than l, so balanced with l's children.
    for (const Leaf& t : made)
      if (t.level > kDepth + 1) work.push_back(t);
    touched.clear(), made.clear();
  }
  std::vector<Leaf> coarse;
  for_each_leaf([&](const Leaf& l) {
    if (l.level > kDepth) coarse.push_back(l);
  });
  coarse_leaves_ = coarse.size();
  return coarse;
}

Leaf LeafSet::locate(int64_t qx, int64_t qy, int64_t qz) const {
  const int64_t q[3] = {qx, qy, qz};
  for (int a = 0; a < 3; ++a)
    if (q[a] < 0 || q[a] >= 2 * nc_[a] * kVoxel) return Leaf{};
  const int64_t i = qx >> (kDepth + 1), j = qy >> (kDepth + 1), k = qz >> (kDepth + 1);
  const int lv = voxel_level_[vindex(i, j, k)];
  if (lv > kDepth) return coarse_leaf(i, j, k, lv);
  Leaf l{int32_t(i * kVoxel), int32_t(j * kVoxel), int32_t(k * kVoxel), kDepth};
  if (lv == kDepth) return l;
  for (int level = kDepth - 1; level >= 0; --level) {
    l = Leaf{int32_t(((qx >> 1) >> level) << level), int32_t(((qy >> 1) >> level) << level),
             int32_t(((qz >> 1) >> level) << level), level};
    if (level == 0 || !split_sub_.contains(leaf_key(l))) return l;
  }
  return l;
}

Leaf LeafSet::face_neighbour(const Leaf& l, int axis, int side) const {
  int64_t q[3] = {2 * int64_t(l.x) + l.size(), 2 * int64_t(l.y) + l.size(), 2 * int64_t(l.z) + l.size()};
  const int64_t lo = 2 * int64_t(l.corner()[axis]);
  q[axis] = side > 0 ? lo + 2 * int64_t(l.size()) + 1 : lo - 1;
  return locate(q[0], q[1], q[2]);
}

std::array<Leaf, 4> LeafSet::ring(const LPoint& p, int axis, int32_t len) const {
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  int64_t q[3] = {2 * int64_t(p.x), 2 * int64_t(p.y), 2 * int64_t(p.z)};
  q[axis] += len;
  static const int db[4] = {-1, 1, 1, -1}, dc[4] = {-1, -1, 1, 1};
  std::array<Leaf, 4> r;
  for (int i = 0; i < 4; ++i) {
    int64_t t[3] = {q[0], q[1], q[2]};
    t[b] += db[i];
    t[c] += dc[i];
    r[size_t(i)] = locate(t[0], t[1], t[2]);
  }
  return r;
}

bool LeafSet::edge_split(const LPoint& p, int axis, int32_t len) const {
  if (len <= 1) return false;
  int level = 0;
  while ((1 << level) < len) ++level;
  for (const Leaf& l : ring(p, axis, len))
    if (l.valid() && l.level < level) return true;
  return false;
}

int LeafSet::in_corners(const Leaf& l) const {
  int n = 0;
  const int32_t s = l.size();
  for (int c = 0; c < 8; ++c)
    n += states_.state({l.x + ((c & 1) ? s : 0), l.y + ((c & 2) ? s : 0), l.z + ((c & 4) ? s : 0)}) == st_in;
  return n;
}

LeafBoundary LeafSet::boundary(const Leaf& l) const {
  LeafBoundary B;
  int8_t slot_to_point[27];
  std::fill(std::begin(slot_to_point), std::end(slot_to_point), int8_t(-1));
  const int32_t s = l.size(), h = s / 2;
  auto add_point = [&](int u, int v, int w) {
    const int sl = local_slot(u, v, w);
    if (slot_to_point[sl] < 0) {
      const LPoint p{l.x + u * h, l.y + v * h, l.z + w * h};
      if (l.level == 0) {  // h is 0 at the finest level: only corners exist there
        const LPoint pc{l.x + (u / 2) * s, l.y + (v / 2) * s, l.z + (w / 2) * s};
        B.point[size_t(B.npoints)] = pc;
      } else {
        B.point[size_t(B.npoints)] = p;
      }
      B.state[size_t(B.npoints)] = states_.state(B.point[size_t(B.npoints)]);
      slot_to_point[sl] = int8_t(B.npoints++);
    }
    return uint8_t(slot_to_point[sl]);
  };
  auto add_edge = [&](uint8_t a, uint8_t b) {
    B.edge[size_t(B.nedges)] = {a, b};
    return uint8_t(B.nedges++);
  };
  auto find_edge = [&](uint8_t a, uint8_t b) {
    for (int e = 0; e < B.nedges; ++e)
      if ((B.edge[size_t(e)][0] == a && B.edge[size_t(e)][1] == b) ||
          (B.edge[size_t(e)][0] == b && B.edge[size_t(e)][1] == a))
        return uint8_t(e);
    return uint8_t(255);
  };
  for (int c = 0; c < 8; ++c) add_point((c & 1) * 2, ((c >> 1) & 1) * 2, ((c >> 2) & 1) * 2);
  // Edges: split ones through their midpoint.
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int ib = 0; ib < 2; ++ib)
      for (int ic = 0; ic < 2; ++ic) {
        int lo[3], hi[3], mid[3];
        lo[a] = 0, hi[a] = 2, mid[a] = 1;
        lo[b] = hi[b] = mid[b] = 2 * ib;
        lo[c] = hi[c] = mid[c] = 2 * ic;
        const LPoint p0{l.x + lo[0] * h, l.y + lo[1] * h, l.z + lo[2] * h};
        const bool sp = l.level > 0 && edge_split(p0, a, s);
        const uint8_t P0 = add_point(lo[0], lo[1], lo[2]), P1 = add_point(hi[0], hi[1], hi[2]);
        if (sp) {
          const uint8_t M = add_point(mid[0], mid[1], mid[2]);
          add_edge(P0, M);
          add_edge(M, P1);
        } else {
          add_edge(P0, P1);
        }
      }
  }
  // Faces: a split face has a centre point, four "+" edges and four sub-faces.
  for (int n = 0; n < 3; ++n) {
    const int u = (n + 1) % 3, v = (n + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const Leaf nb = face_neighbour(l, n, side ? 1 : -1);
      const bool sp = l.level > 0 && nb.valid() && nb.level < l.level;
      auto P = [&](int cu, int cv) {
        int c3[3];
        c3[n] = 2 * side;
        c3[u] = cu;
        c3[v] = cv;
        return add_point(c3[0], c3[1], c3[2]);
      };
      auto push_face = [&](std::initializer_list<uint8_t> cyc) {
        const int f = B.nfaces++;
        int len = 0;
        for (uint8_t p : cyc) B.face[size_t(f)][size_t(len++)] = p;
        B.face_len[size_t(f)] = uint8_t(len);
        B.face_edge_count[size_t(f)] = uint8_t(len);
        for (int i = 0; i < len; ++i)
          B.face_edges[size_t(f)][size_t(i)] = find_edge(B.face[size_t(f)][size_t(i)], B.face[size_t(f)][size_t((i + 1) % len)]);
      };
      if (sp) {
        const uint8_t C = P(1, 1);
        add_edge(C, P(1, 0));
        add_edge(C, P(2, 1));
        add_edge(C, P(1, 2));
        add_edge(C, P(0, 1));
        push_face({P(0, 0), P(1, 0), C, P(0, 1)});
        push_face({P(1, 0), P(2, 0), P(2, 1), C});
        push_face({C, P(2, 1), P(2, 2), P(1, 2)});
        push_face({P(0, 1), C, P(1, 2), P(0, 2)});
      } else {
        // Cycle (0,0) (2,0) (2,2) (0,2) in (u, v) with the midpoints of split edges between.
        std::vector<uint8_t> cyc;
        const int cu[4] = {0, 2, 2, 0}, cv[4] = {0, 0, 2, 2};
        for (int i = 0; i < 4; ++i) {
          const int j = (i + 1) % 4;
          cyc.push_back(P(cu[i], cv[i]));
          const int mu = (cu[i] + cu[j]) / 2, mv = (cv[i] + cv[j]) / 2;
          int m3[3];
          m3[n] = 2 * side;
          m3[u] = mu;
          m3[v] = mv;
          if (slot_to_point[local_slot(m3[0], m3[1], m3[2])] >= 0) cyc.push_back(P(mu, mv));
        }
        const int f = B.nfaces++;
        for (size_t i = 0; i < cyc.size(); ++i) B.face[size_t(f)][i] = cyc[i];
        const int len = int(cyc.size());
        B.face_len[size_t(f)] = uint8_t(len);
        B.face_edge_count[size_t(f)] = uint8_t(len);
        for (int i = 0; i < len; ++i)
          B.face_edges[size_t(f)][size_t(i)] = find_edge(cyc[size_t(i)], cyc[size_t((i + 1) % len)]);
      }
    }
  }
  return B;
}

bool LeafSet::needs_split(const Leaf& l) const {
  const LeafBoundary B = boundary(l);
  bool any_in = false, any_out = false, tag1 = false, tag2 = false;
  for (int p = 0; p < B.npoints; ++p) (B.state[size_t(p)] == st_in ? any_in : any_out) = true;
  for (int e = 0; e < B.nedges; ++e) {
    const uint8_t a = B.state[B.edge[size_t(e)][0]], b = B.state[B.edge[size_t(e)][1]];
    // Both surfaces cross the edge: split, except at the finest level, where the interval's shell is
    // thinner than 1/32 voxel and is left open there (no cell can hold it; the in/out test alone
    // then decides, as for a single surface).
    if (((a == st_out1 && b == st_out2) || (a == st_out2 && b == st_out1)) && l.level > 0) return true;
    if ((a == st_in) != (b == st_in)) {
      const uint8_t t = a == st_in ? b : a;
      tag1 |= t == st_out1;
      tag2 |= t == st_out2;
    }
  }
  if (!any_in || !any_out) return false;
  if (tag1 && tag2 && l.level > 0) return true;  // one cell, two surfaces (paper Fig. 5)
  // Manifold test on the leaf's actual boundary, over its minimal faces (disk_test.hpp).
  return !contour_is_disk(
      B.nedges, B.nfaces, [&](int f) { return int(B.face_edge_count[size_t(f)]); },
      [&](int f, int i) { return int(B.face_edges[size_t(f)][size_t(i)]); },
      [&](int e) { return (B.state[B.edge[size_t(e)][0]] == st_in) != (B.state[B.edge[size_t(e)][1]] == st_in); });
}

void LeafSet::split(const Leaf& l, std::vector<Leaf>& touched, std::vector<Leaf>* made) {
  if (is_split(l)) return;
  if (l.level == 0) throw internal_error("split below the finest lattice level");
  if (l.level > kDepth) {
    set_level(l, uint8_t(l.level - 1));
  } else if (split_list_.size() >= max_splits_) {
    refuse_subdivision();
  } else {
    if (l.level == kDepth) voxel_level_[vindex(l.x / kVoxel, l.y / kVoxel, l.z / kVoxel)] = kSplitVoxel;
    else split_sub_.insert(leaf_key(l), 1);
    split_list_.push_back(l);
  }
  const int32_t s = l.size(), h = s / 2;
  for (int c = 0; c < 8; ++c) {
    const Leaf child{l.x + ((c & 1) ? h : 0), l.y + ((c & 2) ? h : 0), l.z + ((c & 4) ? h : 0), l.level - 1};
    touched.push_back(child);
    if (made) made->push_back(child);
  }
  // 2:1 balance across faces and edges: a neighbour more than one level coarser than the children
  // is split too (recursively).
  const int64_t cx = 2 * int64_t(l.x) + s, cy = 2 * int64_t(l.y) + s, cz = 2 * int64_t(l.z) + s;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int m = std::abs(dx) + std::abs(dy) + std::abs(dz);
        if (m == 0 || m == 3) continue;
        const Leaf n = locate(cx + 2 * dx * s, cy + 2 * dy * s, cz + 2 * dz * s);
        if (!n.valid()) continue;
        if (n.level > l.level) split(n, touched, made);
        const Leaf n2 = locate(cx + 2 * dx * s, cy + 2 * dy * s, cz + 2 * dz * s);
        touched.push_back(n2);
      }
}

}  // namespace ivmesh
