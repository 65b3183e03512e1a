// The continuous field over a volume (DESIGN §4): inside a cell F is the trilinear interpolant of
// its 8 samples; gradients are central differences at samples (one-sided at the volume's edge),
// scaled by 1/spacing, and trilinearly interpolated in between. Positions are voxel index space.
#pragma once
#include "core/vec3.hpp"
#include "core/volume.hpp"

namespace ivmesh {

// Trilinear value at p (clamped into the volume).
double trilinear_value(const Volume& v, Vec3 p);
// Sample-space central-difference gradient at sample (i,j,k), in physical units (1/spacing).
Vec3 sample_gradient(const Volume& v, int64_t i, int64_t j, int64_t k);
// Trilinear interpolation of the sample gradients at p (physical units).
Vec3 trilinear_gradient(const Volume& v, Vec3 p);
// Gradient of the trilinear interpolant itself at p, in index units (d/di, d/dj, d/dk).
Vec3 interpolant_gradient_index(const Volume& v, Vec3 p);

}  // namespace ivmesh
