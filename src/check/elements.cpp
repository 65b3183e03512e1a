// Per-element checks and quality statistics: orientation (inverted / zero volume), total volume,
// and the metrics of quality/metrics.hpp, as Stats and fixed-bin histograms.
#include <cmath>

#include "check/check_internal.hpp"
#include "quality/metrics.hpp"

namespace ivmesh::check_detail {
namespace {

constexpr size_t kChunk = 16384;
constexpr double kTiny = 1e-12;

enum Metric { m_edge_ratio, m_joe_liu, m_dihedral, m_min_dihedral, m_max_dihedral, m_radius_ratio,
              m_scaled_jacobian, m_count };
const char* const kMetricNames[m_count] = {"edge_ratio",       "joe_liu",          "dihedral_deg",
                                           "min_dihedral_deg", "max_dihedral_deg", "radius_ratio",
                                           "scaled_jacobian"};

struct Partial {
  Stats stats[m_count];
  Histogram hist[m_count];
  size_t inverted = 0, zero = 0;
  double volume = 0;
  std::vector<uint64_t> ex_inverted, ex_zero;
  Partial() {
    hist[m_edge_ratio] = Histogram(1, 11, 10);
    hist[m_joe_liu] = Histogram(0, 1, 10);
    hist[m_dihedral] = Histogram(0, 180, 18);
    hist[m_min_dihedral] = Histogram(0, 90, 18);
    hist[m_max_dihedral] = Histogram(60, 180, 12);
    hist[m_radius_ratio] = Histogram(0, 1, 10);
    hist[m_scaled_jacobian] = Histogram(-1, 1, 20);
  }
  void add(int m, double v) {
    stats[m].add(v);
    hist[m].add(v);
  }
  void merge(const Partial& o) {
    for (int m = 0; m < m_count; ++m) {
      stats[m].merge(o.stats[m]);
      hist[m].merge(o.hist[m]);
    }
    inverted += o.inverted;
    zero += o.zero;
    volume += o.volume;
    for (auto i : o.ex_inverted)
      if (ex_inverted.size() < kMaxExamples) ex_inverted.push_back(i);
    for (auto i : o.ex_zero)
      if (ex_zero.size() < kMaxExamples) ex_zero.push_back(i);
  }
};

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

ElementResult analyze_elements(const Mesh& m) {
  ElementResult res;
  for (size_t v = 0; v < m.num_vertices(); ++v)
    if (!std::isfinite(m.x[v]) || !std::isfinite(m.y[v]) || !std::isfinite(m.z[v])) {
      ++res.nonfinite_vertices;
      if (!res.examples.contains("nonfinite_vertices") || res.examples["nonfinite_vertices"].size() < kMaxExamples)
        res.examples["nonfinite_vertices"].push_back(v);
    }
  const size_t nt = m.num_tets(), nh = m.num_hexes();
  const size_t ct = (nt + kChunk - 1) / kChunk, ch = (nh + kChunk - 1) / kChunk, nchunks = ct + ch;
  std::vector<Partial> parts(nchunks);
  const int slabs = std::max(1, std::min<int>(thread_count(), int(nchunks)));
  parallel_slabs(nchunks, slabs, [&](int, size_t c0, size_t c1) {
    for (size_t c = c0; c < c1; ++c) {
      Partial& p = parts[c];
      if (c < ct) {
        const size_t e1 = std::min(nt, (c + 1) * kChunk);
        for (size_t t = c * kChunk; t < e1; ++t) {
          const uint32_t* q = &m.tets[4 * t];
          const TetQuality tq = tet_quality(vertex(m, q[0]), vertex(m, q[1]), vertex(m, q[2]), vertex(m, q[3]));
          p.volume += tq.volume;
          const double scale = kTiny * tq.max_edge * tq.max_edge * tq.max_edge;
          if (std::fabs(tq.volume) <= scale) {
            ++p.zero;
            if (p.ex_zero.size() < kMaxExamples) p.ex_zero.push_back(t);
          } else if (tq.volume < 0) {
            ++p.inverted;
            if (p.ex_inverted.size() < kMaxExamples) p.ex_inverted.push_back(t);
          }
          p.add(m_edge_ratio, tq.edge_ratio);
          p.add(m_joe_liu, tq.joe_liu);
          p.add(m_min_dihedral, tq.min_dihedral);
          p.add(m_max_dihedral, tq.max_dihedral);
          p.add(m_radius_ratio, tq.radius_ratio);
          // dihedral_deg: min/max over all angles, mean of the per-tet minimum; the histogram
          // is of the per-tet minimum too.
          Stats& d = p.stats[m_dihedral];
          d.min = std::min(d.min, tq.min_dihedral);
          d.max = std::max(d.max, tq.max_dihedral);
          d.sum += tq.min_dihedral;
          ++d.count;
          p.hist[m_dihedral].add(tq.min_dihedral);
        }
      } else {
        const size_t b = (c - ct) * kChunk, e1 = std::min(nh, b + kChunk);
        for (size_t h = b; h < e1; ++h) {
          std::array<Vec3, 8> pts;
          for (int i = 0; i < 8; ++i) pts[size_t(i)] = vertex(m, m.hexes[8 * h + size_t(i)]);
          const HexQuality hq = hex_quality(pts);
          p.volume += hq.volume;
          const double scale = kTiny * hq.max_edge * hq.max_edge * hq.max_edge;
          const bool zero = std::fabs(hq.volume) <= scale;
          if (zero) {
            ++p.zero;
            if (p.ex_zero.size() < kMaxExamples) p.ex_zero.push_back(nt + h);
          }
          if (hq.scaled_jacobian <= kTiny) {
            ++p.inverted;
            if (p.ex_inverted.size() < kMaxExamples) p.ex_inverted.push_back(nt + h);
          }
          p.add(m_edge_ratio, hq.edge_ratio);
          p.add(m_scaled_jacobian, hq.scaled_jacobian);
        }
      }
    }
  });
  Partial all;
  for (const Partial& p : parts) all.merge(p);
  res.inverted = all.inverted;
  res.zero_volume = all.zero;
  res.volume = all.volume;
  add_examples(res.examples, "inverted", all.ex_inverted);
  add_examples(res.examples, "zero_volume", all.ex_zero);
  res.quality = nlohmann::json::object();
  res.histograms = nlohmann::json::object();
  for (int k = 0; k < m_count; ++k) {
    const Stats& s = all.stats[k];
    nlohmann::json j;
    j["min"] = s.count ? num(s.min) : nullptr;
    j["max"] = s.count ? num(s.max) : nullptr;
    j["mean"] = s.count ? num(s.mean()) : nullptr;
    j["count"] = s.count;
    res.quality[kMetricNames[k]] = j;
    const Histogram& h = all.hist[k];
    res.histograms[kMetricNames[k]] = {{"lo", h.lo}, {"hi", h.hi}, {"counts", h.counts},
                                       {"below", h.below}, {"above", h.above}};
  }
  return res;
}

}  // namespace ivmesh::check_detail
