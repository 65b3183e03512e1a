#include "quality/project.hpp"

#include "core/field.hpp"

namespace ivmesh {

bool newton_to_iso(const Volume& volume, double iso, Vec3& p, int steps) {
  for (int it = 0; it < steps; ++it) {
    const double f = trilinear_value(volume, p) - iso;
    const Vec3 g = interpolant_gradient_index(volume, p);
    const double g2 = norm2(g);
    if (!(g2 > 1e-30)) return false;
    p = p - (f / g2) * g;
  }
  return true;
}

}  // namespace ivmesh
