#include "quality/summary.hpp"

#include <algorithm>
#include <cmath>

#include "core/parallel.hpp"
#include "quality/metrics.hpp"

namespace ivmesh {
namespace {

constexpr size_t kChunk = 16384;  // fixed chunks: sums do not depend on the thread count
constexpr double kBelowDeg[3] = {5, 10, 15};

struct Worst {
  double value;
  size_t element;
  bool operator<(const Worst& o) const { return value != o.value ? value < o.value : element < o.element; }
};

struct Part {
  Stats edge_ratio, joe_liu, dihedral, radius_ratio, scaled_jacobian;
  size_t below[3] = {0, 0, 0};
  // For the --plots histograms: each tet's smallest and largest dihedral angle, and its Joe-Liu.
  Histogram dihedral_hist{0, 180, 36}, joe_liu_hist{0, 1, 20};
  std::vector<Worst> worst;
  void keep_worst(size_t n) {
    n = std::min(n, worst.size());
    std::partial_sort(worst.begin(), worst.begin() + std::ptrdiff_t(n), worst.end());
    worst.resize(n);
  }
};

// Corner i of element e (arity n) in physical space; a mirroring transform swaps corners so the
// shape keeps its orientation (as apply_physical_transform does when writing).
struct Corners {
  const Mesh& m;
  std::vector<Vec3> pos;  // physical
  bool mirrored;
  Corners(const Mesh& mesh, const Volume& vol) : m(mesh), pos(mesh.num_vertices()), mirrored(vol.transform_determinant() < 0) {
    for (size_t v = 0; v < pos.size(); ++v) {
      const auto p = vol.to_physical(m.x[v], m.y[v], m.z[v]);
      pos[v] = {p[0], p[1], p[2]};
    }
  }
  Vec3 tet(size_t t, int i) const {
    const int j = mirrored && (i == 1 || i == 2) ? 3 - i : i;
    return pos[m.tets[4 * t + size_t(j)]];
  }
  std::array<Vec3, 8> hex(size_t h) const {
    static constexpr int kMirror[8] = {0, 3, 2, 1, 4, 7, 6, 5};
    std::array<Vec3, 8> p;
    for (int i = 0; i < 8; ++i) p[size_t(i)] = pos[m.hexes[8 * h + size_t(mirrored ? kMirror[i] : i)]];
    return p;
  }
};

void add_tet(Part& p, const Corners& c, size_t t) {
  const TetQuality q = tet_quality(c.tet(t, 0), c.tet(t, 1), c.tet(t, 2), c.tet(t, 3));
  p.edge_ratio.add(q.edge_ratio);
  p.joe_liu.add(q.joe_liu);
  p.radius_ratio.add(q.radius_ratio);
  // dihedral_deg as the checker gives it: min/max over all angles, mean of the per-tet minimum
  p.dihedral.min = std::min(p.dihedral.min, q.min_dihedral);
  p.dihedral.max = std::max(p.dihedral.max, q.max_dihedral);
  p.dihedral.sum += q.min_dihedral;
  ++p.dihedral.count;
  for (int k = 0; k < 3; ++k) p.below[k] += q.min_dihedral < kBelowDeg[k];
  // The top bins take 180° and the regular tet's 1 (the histograms' ends are exclusive).
  p.dihedral_hist.add(std::min(q.min_dihedral, 179.999)), p.dihedral_hist.add(std::min(q.max_dihedral, 179.999));
  p.joe_liu_hist.add(std::min(q.joe_liu, 0.99999));
  p.worst.push_back({q.min_dihedral, t});
}

void add_hex(Part& p, const Corners& c, size_t h, size_t nt) {
  const HexQuality q = hex_quality(c.hex(h));
  p.edge_ratio.add(q.edge_ratio);
  p.scaled_jacobian.add(q.scaled_jacobian);
  p.worst.push_back({q.scaled_jacobian, nt + h});
}

nlohmann::json stats_json(const Stats& s) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  if (!s.count) return {{"min", nullptr}, {"max", nullptr}, {"mean", nullptr}, {"count", 0}};
  return {{"min", num(s.min)}, {"max", num(s.max)}, {"mean", num(s.mean())}, {"count", s.count}};
}

nlohmann::json histogram_json(const Histogram& h) {
  return {{"lo", h.lo}, {"hi", h.hi}, {"counts", h.counts}, {"below", h.below}, {"above", h.above}};
}

nlohmann::json worst_json(const Corners& c, const Worst& w, size_t nt) {
  const bool tet = w.element < nt;
  Vec3 centroid;
  if (tet) {
    for (int i = 0; i < 4; ++i) centroid = centroid + 0.25 * c.tet(w.element, i);
    const TetQuality q = tet_quality(c.tet(w.element, 0), c.tet(w.element, 1), c.tet(w.element, 2), c.tet(w.element, 3));
    return {{"element", w.element},          {"centroid", {centroid.x, centroid.y, centroid.z}},
            {"min_dihedral_deg", q.min_dihedral}, {"max_dihedral_deg", q.max_dihedral},
            {"joe_liu", q.joe_liu},          {"edge_ratio", q.edge_ratio}};
  }
  const std::array<Vec3, 8> p = c.hex(w.element - nt);
  for (const Vec3& x : p) centroid = centroid + 0.125 * x;
  return {{"element", w.element}, {"centroid", {centroid.x, centroid.y, centroid.z}}, {"scaled_jacobian", w.value}};
}

}  // namespace

nlohmann::json quality_summary(const Mesh& m, const Volume& volume, size_t worst) {
  const Corners c(m, volume);
  const size_t nt = m.num_tets(), ne = nt + m.num_hexes(), chunks = (ne + kChunk - 1) / kChunk;
  std::vector<Part> parts(chunks);
  parallel_slabs(chunks, std::max(1, std::min(thread_count(), int(chunks))), [&](int, size_t c0, size_t c1) {
    for (size_t k = c0; k < c1; ++k) {
      for (size_t e = k * kChunk; e < std::min(ne, (k + 1) * kChunk); ++e)
        e < nt ? add_tet(parts[k], c, e) : add_hex(parts[k], c, e - nt, nt);
      parts[k].keep_worst(worst);
    }
  });
  Part all;
  for (const Part& p : parts) {
    all.edge_ratio.merge(p.edge_ratio), all.joe_liu.merge(p.joe_liu), all.dihedral.merge(p.dihedral);
    all.radius_ratio.merge(p.radius_ratio), all.scaled_jacobian.merge(p.scaled_jacobian);
    for (int k = 0; k < 3; ++k) all.below[k] += p.below[k];
    all.dihedral_hist.merge(p.dihedral_hist), all.joe_liu_hist.merge(p.joe_liu_hist);
    all.worst.insert(all.worst.end(), p.worst.begin(), p.worst.end());
  }
  all.keep_worst(worst);
  nlohmann::json j = {{"edge_ratio", stats_json(all.edge_ratio)},     {"joe_liu", stats_json(all.joe_liu)},
                      {"dihedral_deg", stats_json(all.dihedral)},     {"radius_ratio", stats_json(all.radius_ratio)},
                      {"scaled_jacobian", stats_json(all.scaled_jacobian)}};
  if (nt) {
    j["tets_below_deg"] = {{"5", all.below[0]}, {"10", all.below[1]}, {"15", all.below[2]}};
    j["histograms"] = {{"dihedral_deg", histogram_json(all.dihedral_hist)}, {"joe_liu", histogram_json(all.joe_liu_hist)}};
  }
  j["worst"] = nlohmann::json::array();
  for (const Worst& w : all.worst) j["worst"].push_back(worst_json(c, w, nt));
  return j;
}

}  // namespace ivmesh
