#include "quality/improve.hpp"

#include <algorithm>
#include <cmath>

#include "core/field.hpp"
#include "core/parallel.hpp"
#include "quality/contract.hpp"
#include "quality/flips.hpp"
#include "quality/improve_context.hpp"
#include "quality/label_roles.hpp"

namespace ivmesh {

using namespace improve_detail;

namespace {

// The surface (1 or 2) a boundary vertex goes onto in step 1, 0 if none: a sliding vertex farther
// than kProjectFrom from it (first order). Features stay, even far off: the trilinear interpolant
// rounds true corners and edges.
int projection_surface(const Context& c, uint32_t v) {
  const Role r = c.roles.role[v];
  const int s = r == Role::surface1 ? 1 : r == Role::surface2 ? 2 : 0;
  if (s == 0) return 0;
  const Vec3 p = vpos(c.m, v);
  const double g = norm(interpolant_gradient_index(c.vol, p));
  return std::abs(trilinear_value(c.vol, p) - c.iso[s - 1]) <= kProjectFrom * g ? 0 : s;
}

constexpr int kCycles = 3;  // smoothing, then contraction and flips, this many times
constexpr double kSmoothShare[kCycles] = {0.5, 0.75, 1.0};  // of the smoothing budget, by the end of each cycle
constexpr int kPassesPerCycle = 2;
// Batches are taken from this many of the worst vertices left, so the budget, checked between
// batches, goes to the worst first (from the whole order, a tet's four vertices, neighbours,
// fell in four batches each as long as the pass, and the last was often cut off by the budget).
constexpr size_t kWindow = 8192;
constexpr int kFlipRounds = 3;    // per cycle, while they change something
// The sequential steps' work, in tet evaluations per tet of the mesh: the bound that keeps the
// stage within the extraction's time where many tets are bad (real images).
constexpr double kBudgetPerTet = 16;
// The same for contractions and flips, apart: smoothing may spend its own first.
constexpr double kTopoBudgetPerTet = 16;

// The cached qualities are exact (contraction and flips read them instead of evaluating again);
// bad tets are chosen and ranked at float precision, where closer values are noise.
float ranked(double q) { return float(q); }

// Each tet's quality (slabs in parallel; each value depends on its tet alone), and the worst
// squared edge ratio into c.ratio2_cap.
std::vector<double> all_qualities(Context& c) {
  const size_t nt = c.m.num_tets();
  std::vector<double> q(nt);
  const int slabs = std::max(1, std::min(thread_count(), int(nt / 65536)));
  std::vector<double> ratio2(static_cast<size_t>(slabs), 0.0);
  parallel_slabs(nt, slabs, [&](int s, size_t b, size_t e) {
    for (size_t t = b; t < e; ++t) {
      double r2 = 0;
      q[t] = tet_objective(c.frame, c.m, t, r2);
      ratio2[size_t(s)] = std::max(ratio2[size_t(s)], r2);
    }
  });
  c.ratio2_cap = *std::max_element(ratio2.begin(), ratio2.end());
  return q;
}

// The tets below the target among `tets`, their cached quality refreshed first.
std::vector<size_t> refresh(const Context& c, std::vector<double>& q, const std::vector<size_t>& tets) {
  std::vector<size_t> bad;
  for (size_t t : tets)
    if (ranked(q[t] = c.tet_q(t)) < kTargetQuality) bad.push_back(t);
  return bad;
}

// The tets below the target, worst first (ties by index).
std::vector<size_t> bad_worst_first(const std::vector<double>& q) {
  std::vector<size_t> bad;
  for (size_t t = 0; t < q.size(); ++t)
    if (ranked(q[t]) < kTargetQuality) bad.push_back(t);
  std::sort(bad.begin(), bad.end(), [&](size_t a, size_t b) {
    const float qa = ranked(q[a]), qb = ranked(q[b]);
    return qa < qb || (qa == qb && a < b);
  });
  return bad;
}

// The tets whose edge ratio is above kRatioTarget, highest first (ties by index). Such a tet's
// ratio term is below ratio_weight / kRatioTarget, so only tets whose cached quality is at most
// that (a hair more: rounding) are measured, not the whole mesh each round.
std::vector<size_t> long_tets(const Context& c, const std::vector<double>& q) {
  const float bound = float(c.frame.ratio_weight / kRatioTarget * (1 + 1e-6));
  std::vector<std::pair<double, size_t>> key;
  for (size_t t = 0; t < q.size(); ++t) {
    if (!(ranked(q[t]) <= bound)) continue;
    const double r2 = tet_edge_ratio2(c.frame, c.m, t);
    if (r2 > kRatioTarget * kRatioTarget) key.push_back({-r2, t});
  }
  std::sort(key.begin(), key.end());
  std::vector<size_t> out;
  for (const auto& k : key) out.push_back(k.second);
  return out;
}

// Contraction then flip rounds, each while it changes something and `budget` (of
// st.topo_evaluations) lasts.
void topology_rounds(Context& c, std::vector<double>& q, size_t budget, int rounds, ImproveStats& st) {
  for (int round = 0; round < rounds && st.topo_evaluations < budget && c.frame.ratio_weight > 0; ++round) {
    const ContractCounts n = ratio_contract_round(c, q, long_tets(c, q), budget - st.topo_evaluations);
    st.topo_evaluations += n.evaluations;
    st.contracted += n.contracted;
    if (n.contracted == 0) break;
  }
  for (int round = 0; round < rounds && st.topo_evaluations < budget; ++round) {
    const ContractCounts n = contract_round(c, q, bad_worst_first(q), budget - st.topo_evaluations);
    st.topo_evaluations += n.evaluations;
    st.contracted += n.contracted;
    if (n.contracted == 0) break;
  }
  for (int round = 0; round < rounds && st.topo_evaluations < budget; ++round) {
    const FlipCounts n = flip_round(c, q, bad_worst_first(q), budget - st.topo_evaluations);
    st.topo_evaluations += n.evaluations;
    st.flips23 += n.flips23;
    st.edge_removals += n.removals;
    st.boundary_flips += n.boundary;
    if (n.flips23 + n.removals + n.boundary == 0) break;
  }
}

// The vertices of the bad tets, the one with the worst tet first (ties by index).
std::vector<uint32_t> worst_first(const Context& c, const std::vector<double>& q, const std::vector<size_t>& bad) {
  std::vector<std::pair<float, uint32_t>> key;
  for (uint32_t v : vertices_of(bad, 4, [&](size_t t, int k) { return c.m.tets[4 * t + size_t(k)]; })) {
    float w = 2;
    for (const uint32_t* t = c.tets.begin(v); t != c.tets.end(v); ++t) w = std::min(w, ranked(q[*t]));
    key.push_back({w, v});
  }
  std::sort(key.begin(), key.end());
  std::vector<uint32_t> order;
  for (const auto& k : key) order.push_back(k.second);
  return order;
}

// The next batch from `order`'s first kWindow vertices: in order, each vertex that is no neighbour of one already taken,
// nor (for boundary vertices) a corner of a boundary face touching its faces (the fold guard looks
// at those): so a batch's vertices can move at once, none seeing another move. The others stay in
// `order`, in order, for the next batch.
std::vector<uint32_t> next_batch(const Context& c, std::vector<uint32_t>& order, std::vector<uint32_t>& stamp,
                                 uint32_t id) {
  std::vector<uint32_t> batch, rest;
  for (size_t i = 0; i < order.size(); ++i) {
    const uint32_t v = order[i];
    if (i >= kWindow || stamp[v] == id) {
      rest.push_back(v);
      continue;
    }
    batch.push_back(v);
    for (const uint32_t* t = c.tets.begin(v); t != c.tets.end(v); ++t)
      for (int k = 0; k < 4; ++k) stamp[c.m.tets[4 * size_t(*t) + size_t(k)]] = id;
    for (const uint32_t* f = c.tris.begin(v); f != c.tris.end(v); ++f)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = c.m.tris[3 * size_t(*f) + size_t(k)];
        for (const uint32_t* h = c.tris.begin(a); h != c.tris.end(a); ++h)
          for (int j = 0; j < 3; ++j) stamp[c.m.tris[3 * size_t(*h) + size_t(j)]] = id;
      }
  }
  order.swap(rest);
  return batch;
}

// One pass: batches in parallel until `order` is done or the budget spent (checked between
// batches, on exact counts). Returns the vertices moved, in increasing index order.
std::vector<uint32_t> smooth_pass(Context& c, std::vector<uint32_t> order, size_t budget, ImproveStats& st) {
  constexpr size_t kTask = 64;
  std::vector<uint32_t> stamp(c.m.num_vertices(), 0), moved;
  for (uint32_t id = 1; !order.empty(); ++id) {
    if (st.evaluations > budget) {
      st.budget_spent = true;
      break;
    }
    const std::vector<uint32_t> batch = next_batch(c, order, stamp, id);
    std::vector<uint8_t> did(batch.size(), 0);
    std::vector<size_t> used((batch.size() + kTask - 1) / kTask, 0);
    parallel_tasks(used.size(), thread_count(), [&](int, size_t task) {
      const size_t e0 = Context::evals;
      for (size_t i = task * kTask; i < std::min(batch.size(), (task + 1) * kTask); ++i) did[i] = smooth_vertex(c, batch[i]);
      used[task] = Context::evals - e0;
    });
    for (size_t u : used) st.evaluations += u;
    for (size_t i = 0; i < batch.size(); ++i)
      if (did[i]) moved.push_back(batch[i]);
  }
  std::sort(moved.begin(), moved.end());
  return moved;
}

}  // namespace

// Step 1 (improve_context.hpp).
std::vector<uint32_t> improve_detail::project_boundary(Context& c, double target) {
  std::vector<uint32_t> moved;
  for (uint32_t v = 0; v < c.m.num_vertices(); ++v) {
    const int surface = projection_surface(c, v);
    if (surface == 0) continue;
    const Vec3 was = vpos(c.m, v);
    Vec3 on = was;
    if (!c.onto_level(c.iso[surface - 1], on, 2.0)) continue;
    const double before = c.star_min(v);
    const Context::Guard guard = c.guard(v);
    // All the way, else as far toward it as the star allows.
    for (const double lambda : {1.0, 0.75, 0.5, 0.25}) {
      set_pos(c.m, v, was + lambda * (on - was));
      if (c.star_min(v) >= std::min(before, target) && c.kept(v, guard)) break;
      set_pos(c.m, v, was);
    }
    if (!(vpos(c.m, v) == was)) moved.push_back(v);
  }
  return moved;
}

ImproveStats improve_tets(Mesh& m, const Volume& vol, const ImproveOptions& o) {
  ImproveStats st;
  if (m.num_tets() == 0) return st;
  Context c = m.has_label_pairs() ? Context(m, vol, 0, 0, label_vertex_roles(m, vol, o.curved_interfaces))
                                  : Context(m, vol, o.iso1, o.iso2);
  if (m.has_label_pairs()) c.frame.ratio_weight = 0;
  st.fixed_features = c.roles.features;
  std::vector<double> q = all_qualities(c);
  st.worst_before = ranked(*std::min_element(q.begin(), q.end()));
  st.bad_before = size_t(std::count_if(q.begin(), q.end(), [](double x) { return ranked(x) < kTargetQuality; }));
  const int effort = o.effort == ImproveEffort::high ? kHighEffort : 1;
  const size_t budget = size_t(kBudgetPerTet * effort * double(m.num_tets()));
  const std::vector<uint32_t> projected = project_boundary(c, kTargetQuality);
  st.projected = projected.size();
  refresh(c, q, items_around(c.tets, projected));
  c.take_levels();
  // Progress: the first projection 5%, each cycle's passes and rounds 30% (passes 60% of it).
  auto report = [&](double f) {
    if (o.progress) o.progress(f);
  };
  report(0.05);
  // Step 2: cycles of smoothing passes over the vertices of the bad tets (later passes look only
  // around what moved), then flips, which free vertices the smoothing could not move far.
  // Each cycle may spend its share of both budgets (what an earlier one left, too); the first
  // smooths most, so topology changes come where smoothing could not help.
  const size_t topo_budget = size_t(kTopoBudgetPerTet * effort * double(m.num_tets()));
  for (int cycle = 1; cycle <= kCycles; ++cycle) {
    const size_t smooth_until = size_t(double(budget) * kSmoothShare[cycle - 1]);
    const size_t topo_until = topo_budget / kCycles * size_t(cycle);
    std::vector<size_t> bad = bad_worst_first(q);
    for (int pass = 0; pass < kPassesPerCycle * effort && !bad.empty() && st.evaluations <= smooth_until; ++pass) {
      ++st.passes;
      const std::vector<uint32_t> moved = smooth_pass(c, worst_first(c, q, bad), smooth_until, st);
      st.smoothed += moved.size();
      bad = refresh(c, q, items_around(c.tets, moved));
      report(0.05 + 0.3 * (cycle - 1 + 0.6 * (pass + 1) / (kPassesPerCycle * effort)));
    }
    topology_rounds(c, q, topo_until, kFlipRounds * effort, st);
    report(0.05 + 0.3 * cycle);
  }

  const std::vector<uint32_t> again = project_boundary(c, kTargetQuality);  // what the smoothing made room for
  st.projected += again.size();
  refresh(c, q, items_around(c.tets, again));
  st.worst_after = ranked(*std::min_element(q.begin(), q.end()));
  st.bad_after = size_t(std::count_if(q.begin(), q.end(), [](double x) { return ranked(x) < kTargetQuality; }));
  if (st.contracted) drop_unused_vertices(m);
  return st;
}

}  // namespace ivmesh
