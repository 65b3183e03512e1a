#include "quality/project.hpp"

#include <cmath>

#include "core/field.hpp"

namespace ivmesh {

bool newton_to_iso(const Volume& volume, double iso, Vec3& p, int steps, double max_step) {
  for (int it = 0; it < steps; ++it) {
    const double f = trilinear_value(volume, p) - iso;
    const Vec3 g = interpolant_gradient_index(volume, p);
    const double g2 = norm2(g);
    if (!(g2 > 1e-30)) return false;
    const Vec3 step = (f / g2) * g;
    const double l = norm(step);
    p = p - (l > max_step ? max_step / l : 1.0) * step;
  }
  return true;
}

bool onto_level(const Volume& vol, double level, Vec3& p, double max_jump) {
  const Vec3 start = p;
  if (!newton_to_iso(vol, level, p, 8, 0.5) || norm2(p - start) > max_jump * max_jump) return false;
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= -0.5 && p[a] <= double(vol.dims[size_t(a)]) - 0.5)) return false;
  const double g = norm(interpolant_gradient_index(vol, p));
  return g > 0 && std::abs(trilinear_value(vol, p) - level) <= 1e-3 * g;
}

}  // namespace ivmesh
