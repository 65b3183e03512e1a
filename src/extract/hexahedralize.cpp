#include "extract/hexahedralize.hpp"

namespace ivmesh {

HexStats hexahedralize(DualContext& ctx) {
  HexStats st;
  const FieldSampler& S = ctx.sampler();
  Mesh& m = ctx.mesh();
  const int64_t ex = S.ext(0), ey = S.ext(1), ez = S.ext(2);
  // VTK hex order of the cells around a sample: (0,0,0) (1,0,0) (1,1,0) (0,1,0) then z+1.
  static const int order[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  // Hex faces (outward) and the sample neighbour across each.
  static const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  static const int across[6][3] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};
  for (int64_t k = 1; k + 1 < ez; ++k)
    for (int64_t j = 1; j + 1 < ey; ++j)
      for (int64_t i = 1; i + 1 < ex; ++i) {
        const LPoint p{int32_t(i * kVoxel), int32_t(j * kVoxel), int32_t(k * kVoxel)};
        if (ctx.states().state(p) != st_in) continue;
        uint32_t v[8];
        for (int c = 0; c < 8; ++c) {
          const Leaf cell{int32_t((i - 1 + order[c][0]) * kVoxel), int32_t((j - 1 + order[c][1]) * kVoxel),
                          int32_t((k - 1 + order[c][2]) * kVoxel), kDepth};
          uint32_t a = 0;
          if (ctx.kind(cell) == LeafKind::boundary) a = ctx.minimizer(cell);
          else a = ctx.lattice_vertex({cell.x + kVoxel / 2, cell.y + kVoxel / 2, cell.z + kVoxel / 2});
          v[c] = a;
        }
        m.hexes.insert(m.hexes.end(), v, v + 8);
        m.hex_region.push_back(1);
        ++st.hexes;
        for (int f = 0; f < 6; ++f) {
          const LPoint q{p.x + across[f][0] * kVoxel, p.y + across[f][1] * kVoxel, p.z + across[f][2] * kVoxel};
          const uint8_t sq = ctx.states().state(q);
          if (sq == st_in) continue;
          m.quads.insert(m.quads.end(), {v[faces[f][0]], v[faces[f][1]], v[faces[f][2]], v[faces[f][3]]});
          m.quad_tag.push_back(sq);
        }
      }
  return st;
}

}  // namespace ivmesh
