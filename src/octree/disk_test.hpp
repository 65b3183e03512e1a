// Ju et al.'s collapse test on a cell's boundary, the one pure function behind the leaf set's
// manifold test (LeafSet::needs_split, on a leaf's actual boundary with its midpoints) and leaf
// selection's corner test (a plain cube): the dual contour is one disk when every face has at most
// two crossing edges and the crossing edges are connected through the faces.
#pragma once
#include <cstdint>

namespace ivmesh {

// nedges ≤ 48 edges; face f's edges are face_edges(f, i) for i < face_len(f) (255: none);
// crossing(e): whether edge e has one end in and one out.
template <class FaceLen, class FaceEdge, class Crossing>
bool contour_is_disk(int nedges, int nfaces, FaceLen&& face_len, FaceEdge&& face_edges, Crossing&& crossing) {
  int parent[48];
  for (int e = 0; e < nedges; ++e) parent[e] = e;
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int f = 0; f < nfaces; ++f) {
    int first = -1, count = 0;
    for (int i = 0; i < face_len(f); ++i) {
      const int e = face_edges(f, i);
      if (e == 255 || !crossing(e)) continue;
      ++count;
      if (first < 0) first = e;
      else parent[find(e)] = find(first);
    }
    if (count > 2) return false;
  }
  int root = -1;
  for (int e = 0; e < nedges; ++e) {
    if (!crossing(e)) continue;
    if (root < 0) root = find(e);
    else if (find(e) != root) return false;
  }
  return true;
}

}  // namespace ivmesh
