// How a voxel cell with several labels is cut (issue 19; DESIGN §4 "Labels"): each of the cell's
// six Kuhn tets (the Freudenthal triangulation, whose face diagonals run from each face's lowest
// corner to its highest) is split by the argmax of its linearly interpolated label indicators, the
// multi-material marching tetrahedra. That is the documented rule for ambiguous configurations:
// on a simplex the partition has no ambiguous case and every union of labels has a manifold
// boundary, so no subdivision is needed. An interface between two labels lies midway between their
// samples: a flat voxel-face staircase where the labels are, chamfered at convex edges.
// - one label: the tet;
// - two labels, 3+1: the odd corner's tet cut at its three edge midpoints, and the prism left;
// - two labels, 2+2: two prisms meeting at the quad of the four mixed edges' midpoints;
// - three or four labels: every face by the face rule, coned to the tet's centroid.
// Face rule (a pure function of the face's labels, so neighbours agree): one label: the triangle;
// two labels: the odd corner's triangle and a quad; three: six triangles around the centroid.
// Every quad is split by the diagonal through its smallest-keyed vertex, which also makes every
// prism tetrahedralizable without a Steiner point. Junction curves (three labels) run through face
// centroids and tet centroids, junction points (four labels) are tet centroids. Volumes: exact for
// flat interfaces; a convex corner loses a little (a one-voxel label keeps half a voxel), which
// the component biases give back (component_bias.hpp: they move the cut points, not this table).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

namespace ivmesh {

// A point of a split tet: a corner (0..3), the midpoint of edge (a, b), the centroid of face
// (a, b, c) or the tet's centre; the caller maps them to mesh vertices.
struct SplitPoint {
  enum Kind : uint8_t { corner, edge, face, centre } kind;
  std::array<uint8_t, 3> v;  // the corners it is made from (unused slots 0)
};

struct SplitPiece {
  std::array<uint8_t, 4> p;  // indices into KuhnSplit::points
  uint16_t label;
};

// At most N elements in place: a split is made per mixed Kuhn tet (more than a million on the
// frog, several times over for the component biases), so it does not touch the heap.
template <class T, size_t N>
class InlineVec {
 public:
  void push_back(const T& x) { d_[n_++] = x; }
  size_t size() const { return n_; }
  const T& operator[](size_t i) const { return d_[i]; }
  const T* begin() const { return d_.data(); }
  const T* end() const { return d_.data() + n_; }

 private:
  std::array<T, N> d_{};
  size_t n_ = 0;
};

struct KuhnSplit {
  InlineVec<SplitPoint, 16> points;  // 4 corners, 6 edges, 4 faces and a centre at most
  InlineVec<SplitPiece, 24> pieces;  // 6 per face when coned; not yet oriented: the caller orients by signed volume
};

// Splits a tet with corner labels `label` whose corners have the ordering keys `key` (a global
// order for quad diagonals: the same in every tet that shares a face). One piece when the labels
// are all equal.
// coned: the 3-4 label split (face rule coned to the centre) for two labels too, for tets whose
// prisms would twist inside out when --smooth-labels or a component bias moves the cut points.
KuhnSplit split_kuhn_tet(const std::array<uint16_t, 4>& label, const std::array<uint64_t, 4>& key, bool coned = false);

}  // namespace ivmesh
