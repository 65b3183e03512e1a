// Digital-topology repair of the in-set for hexahedral meshing.
//
// A uniform dual-contouring hex mesh is the union of the dual cubes of the in-samples (the cube of
// a sample has the minimisers of its 8 surrounding voxel cells as corners). Combinatorially that is
// the union of closed unit cubes centred on the in-samples, and its boundary is a closed 2-manifold
// exactly when the in-set is *well-composed* (Latecki, "3D well-composed pictures", Graphical Models
// and Image Processing 59(3), 1997): no 2×2 square of samples (a voxel cell's face) holds the
// checkerboard C1 (two diagonal samples in, the other two out), and no 2×2×2 block (a voxel cell)
// holds C2 (two antipodal samples in, the other six out) or its complement (six in, two antipodal
// out). C1 makes a non-manifold boundary edge (the dual edge of the face), C2 a non-manifold vertex
// (the cell's minimiser).
//
// The repair only ever turns out-samples in (the digital-manifold repair of Siqueira, Latecki et
// al., "Topological repairing of 3D digital images", JMIV 2008, restricted to additions): at every
// critical configuration, one of its out-samples becomes in — the one whose value lies nearest its
// surface (|F − α| / |∇F|, or the distance to the outer sphere, in physical units), so the surface
// moves least; ties go to the lowest sample index. Cells are revisited around each flip until no
// critical configuration remains. Additions only make the process monotone: it ends after at most
// one flip per sample, and a filled volume is well-composed, so the fixed point always exists. The
// order (cells by index, a sorted work list per round) makes it deterministic.
//
// The volume's edge needs no case of its own: the pad samples beyond the volume are out (void, or
// outer for `exterior --outer box`) and never flipped, and no critical configuration can contain
// them (a square or block that reaches the pad has a whole row or face of pad samples, which
// leaves no room for a diagonal in-pair or for six in-samples). Flipped samples keep the tag logic
// intact: a hex face's tag is the state of the out-sample across it, which the repair never
// changes.
//
// The flips come back as a point-state overlay (PointStates) that the leaf set starts from, so the
// cell masks and the Hermite data all see the repaired set.
#pragma once
#include <cstddef>

#include "octree/point_states.hpp"
#include "octree/sampler.hpp"

namespace ivmesh {

struct WellComposedStats {
  size_t flipped = 0;         // out-samples turned in
  size_t rounds = 0;          // work-list rounds until the fixed point
  size_t critical_found = 0;  // critical configurations met (each fixed by one flip)
};

// True when the 8 in-bits of a 2×2×2 block (bit dx | dy<<1 | dz<<2) hold a critical configuration.
bool critical_block(unsigned mask);

// The repaired states; `stats` (optional) gets the counts.
PointStates make_well_composed(const FieldSampler& sampler, WellComposedStats* stats = nullptr);

}  // namespace ivmesh
