// A scalar volume (DESIGN §1): samples on a regular grid, x fastest, converted to float.
// Sample (i,j,k) sits at origin + direction · (spacing ⊙ (i,j,k)); direction[r][c] is component r
// of grid axis c's unit vector. All meshing works in voxel index space; the transform is applied
// once, when writing.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ivmesh {

using Mat3 = std::array<std::array<double, 3>, 3>;

inline Mat3 identity3() { return Mat3{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}; }

struct Volume {
  std::array<int64_t, 3> dims{0, 0, 0};
  std::array<double, 3> spacing{1, 1, 1};
  std::array<double, 3> origin{0, 0, 0};
  Mat3 direction = identity3();
  std::vector<float> data;
  std::string sample_type = "float32";  // the file's sample type, for `info`

  size_t size() const { return size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]); }
  size_t index(int64_t i, int64_t j, int64_t k) const {
    return size_t(i) + size_t(dims[0]) * (size_t(j) + size_t(dims[1]) * size_t(k));
  }
  float at(int64_t i, int64_t j, int64_t k) const { return data[index(i, j, k)]; }
  float& at(int64_t i, int64_t j, int64_t k) { return data[index(i, j, k)]; }

  // Physical position of a point given in voxel index coordinates.
  std::array<double, 3> to_physical(double i, double j, double k) const {
    const double s[3] = {i * spacing[0], j * spacing[1], k * spacing[2]};
    std::array<double, 3> p{};
    for (int r = 0; r < 3; ++r)
      p[r] = origin[r] + direction[r][0] * s[0] + direction[r][1] * s[1] + direction[r][2] * s[2];
    return p;
  }
  // Determinant of direction·diag(spacing): negative means the index→physical map mirrors.
  double transform_determinant() const;
  // The inverse of direction·diag(spacing), by cofactors: maps a physical offset from the origin
  // to voxel index coordinates. Throws an input Error when the matrix is singular.
  Mat3 index_matrix() const;
  // Voxel index coordinates of a physical position (the inverse of to_physical).
  std::array<double, 3> to_index(const Mat3& index_matrix, double x, double y, double z) const {
    const double d[3] = {x - origin[0], y - origin[1], z - origin[2]};
    std::array<double, 3> p{};
    for (int r = 0; r < 3; ++r) p[r] = index_matrix[r][0] * d[0] + index_matrix[r][1] * d[1] + index_matrix[r][2] * d[2];
    return p;
  }
};

// The lo and hi quantiles (0..1) of the finite samples among at most ~max_samples evenly strided
// ones (nearest rank); {0, 0} when none is finite. One estimate for the slice window and the
// denoising scale.
std::array<double, 2> sample_percentiles(const Volume& v, double lo, double hi, size_t max_samples);

// Makes an empty volume of the given size (values 0), spacing 1, origin 0, identity directions.
Volume make_volume(int64_t nx, int64_t ny, int64_t nz);

}  // namespace ivmesh
