#include "quality/improve.hpp"

#include <algorithm>
#include <cmath>

#include "core/field.hpp"
#include "core/parallel.hpp"
#include "quality/improve_context.hpp"

namespace ivmesh {

using namespace improve_detail;

namespace {

constexpr int kPasses = 4;
// The sequential steps' work, in tet evaluations per tet of the mesh: the bound that keeps the
// stage within the extraction's time where many tets are bad (real images).
constexpr double kBudgetPerTet = 16;
// Boundary vertices nearer their surface than this (first order, voxels) are left where they are.
constexpr double kProjectFrom = 0.05;

// Each tet's quality (slabs in parallel; each value depends on its tet alone).
std::vector<float> all_qualities(const Context& c) {
  const size_t nt = c.m.num_tets();
  std::vector<float> q(nt);
  const int slabs = std::max(1, std::min(thread_count(), int(nt / 65536)));
  parallel_slabs(nt, slabs, [&](int, size_t b, size_t e) {
    for (size_t t = b; t < e; ++t) q[t] = float(tet_objective(c.frame, c.m, t));
  });
  return q;
}

// The tets below the target among `tets`, their cached quality refreshed first.
std::vector<size_t> refresh(const Context& c, std::vector<float>& q, const std::vector<size_t>& tets) {
  std::vector<size_t> bad;
  for (size_t t : tets)
    if ((q[t] = float(c.tet_q(t))) < kTargetQuality) bad.push_back(t);
  return bad;
}

bool off_surface(const Context& c, uint32_t v) {
  const Role r = c.roles.role[v];
  if (r != Role::surface1 && r != Role::surface2) return false;
  const Vec3 p = vpos(c.m, v);
  const double g = norm(interpolant_gradient_index(c.vol, p));
  return !(std::abs(trilinear_value(c.vol, p) - c.iso[r == Role::surface1 ? 0 : 1]) <= kProjectFrom * g);
}

// The vertices of the bad tets, the one with the worst tet first (ties by index).
std::vector<uint32_t> worst_first(const Context& c, const std::vector<float>& q, const std::vector<size_t>& bad) {
  std::vector<std::pair<float, uint32_t>> key;
  for (uint32_t v : vertices_of(bad, 4, [&](size_t t, int k) { return c.m.tets[4 * t + size_t(k)]; })) {
    float w = 2;
    for (const uint32_t* t = c.tets.begin(v); t != c.tets.end(v); ++t) w = std::min(w, q[*t]);
    key.push_back({w, v});
  }
  std::sort(key.begin(), key.end());
  std::vector<uint32_t> order;
  for (const auto& k : key) order.push_back(k.second);
  return order;
}

// Step 1: boundary vertices onto their isosurface, where the star stays as good as it was or at
// least at the target, and no boundary face flips. Returns the vertices moved.
std::vector<uint32_t> project_boundary(Context& c) {
  std::vector<uint32_t> moved;
  for (uint32_t v = 0; v < c.m.num_vertices(); ++v) {
    if (!off_surface(c, v)) continue;
    const Vec3 was = vpos(c.m, v);
    Vec3 p = was;
    if (!c.constrain(v, p)) continue;
    const double before = c.star_min(v);
    const std::vector<Vec3> normals = c.face_normals(v);
    set_pos(c.m, v, p);
    if (c.star_min(v) >= std::min(before, kTargetQuality) && c.faces_kept(v, normals)) moved.push_back(v);
    else set_pos(c.m, v, was);
  }
  return moved;
}

}  // namespace

ImproveStats improve_tets(Mesh& m, const Volume& vol, const ImproveOptions& o) {
  ImproveStats st;
  if (m.num_tets() == 0) return st;
  Context c(m, vol, o.iso1, o.iso2);
  st.fixed_features = c.roles.features;
  std::vector<float> q = all_qualities(c);
  st.worst_before = *std::min_element(q.begin(), q.end());
  st.bad_before = size_t(std::count_if(q.begin(), q.end(), [](float x) { return x < kTargetQuality; }));
  const size_t budget = size_t(kBudgetPerTet * double(m.num_tets()));
  const std::vector<uint32_t> projected = project_boundary(c);
  st.projected = projected.size();
  refresh(c, q, items_around(c.tets, projected));
  std::vector<size_t> bad;
  for (size_t t = 0; t < q.size(); ++t)
    if (q[t] < kTargetQuality) bad.push_back(t);
  // Step 2: passes over the vertices of the bad tets; later passes look only around what moved.
  for (int pass = 0; pass < kPasses && !bad.empty(); ++pass) {
    ++st.passes;
    std::vector<uint32_t> moved;
    for (uint32_t v : worst_first(c, q, bad)) {
      if (c.evals > budget) {
        st.budget_spent = true;
        break;
      }
      if (smooth_vertex(c, v)) moved.push_back(v);
    }
    st.smoothed += moved.size();
    bad = refresh(c, q, items_around(c.tets, moved));
  }
  st.evaluations = c.evals;
  st.worst_after = *std::min_element(q.begin(), q.end());
  return st;
}

}  // namespace ivmesh
