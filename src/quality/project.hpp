// Projection onto an isosurface F = α of the trilinear interpolant (paper §7: boundary vertices
// are put back on the surface by Newton steps). Index space.
#pragma once
#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh {

// `steps` Newton steps p ← p − (F(p) − iso) ∇F / |∇F|² along the interpolant's gradient, each at
// most max_step long (damped: on a plateau the full step overshoots). False (p then partly moved)
// where the gradient vanishes.
bool newton_to_iso(const Volume& volume, double iso, Vec3& p, int steps = 4, double max_step = 1e300);

// Damped Newton steps from p onto F = level (the improvement's constraint for sliding boundary
// vertices, tets and hexes alike); false when they jump farther than max_jump (another sheet),
// leave the volume or do not converge.
bool onto_level(const Volume& volume, double level, Vec3& p, double max_jump);

}  // namespace ivmesh
