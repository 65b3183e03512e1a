#include "quality/project.hpp"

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

}  // namespace ivmesh
