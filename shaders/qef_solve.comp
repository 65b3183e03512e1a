// qef_solve: per cell, the QEF minimiser: truncated pseudo-inverse around the mass point; outside
// the cell shrunk by a margin, the constrained minimiser over that box's faces, edges and corners;
// clamped into the cell. Twin of ivmesh::ref::qef_solve_one (src/octree/ref/qef_solve.cpp): the
// same Jacobi sweeps and candidates in the same order, `precise` doubles.
#version 450
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Qef { double qef[]; };
layout(std430, binding = 1) writeonly buffer X { double xo[]; };
layout(std430, binding = 2) writeonly buffer Y { double yo[]; };
layout(std430, binding = 3) writeonly buffer Z { double zo[]; };

layout(push_constant) uniform Params {
  double sx, sy, sz;
  double size;  // cell edge, voxels
  uint n;
  uint first;  // chunked dispatch: invocation t solves cell first + t of the windows
} p;

const double kMargin = 0.05lf;  // ref::kCellMargin
const int kSym[9] = int[9](0, 1, 2, 1, 3, 4, 2, 4, 5);

// x = c + Σ_k v_k (v_kᵀ r)/w_k, r = b − M c, over the eigenpairs of M kept by the truncation.
void solve_about(in double m6[6], in double b[3], in double c[3], out double x[3]) {
  precise double A[3][3] = double[3][3](double[3](m6[0], m6[1], m6[2]), double[3](m6[1], m6[3], m6[4]),
                                        double[3](m6[2], m6[4], m6[5]));
  precise double V[3][3] = double[3][3](double[3](1.0lf, 0.0lf, 0.0lf), double[3](0.0lf, 1.0lf, 0.0lf),
                                        double[3](0.0lf, 0.0lf, 1.0lf));
  for (int sweep = 0; sweep < 12; ++sweep) {
    precise double off = A[0][1] * A[0][1] + A[0][2] * A[0][2] + A[1][2] * A[1][2];
    if (off < 1e-30lf) break;
    for (int pp = 0; pp < 2; ++pp)
      for (int qq = pp + 1; qq < 3; ++qq) {
        if (abs(A[pp][qq]) < 1e-300lf) continue;
        precise double theta = (A[qq][qq] - A[pp][pp]) / (2.0lf * A[pp][qq]);
        precise double t = (theta >= 0.0lf ? 1.0lf : -1.0lf) / (abs(theta) + sqrt(theta * theta + 1.0lf));
        precise double cs = 1.0lf / sqrt(t * t + 1.0lf);
        precise double sn = t * cs;
        for (int k = 0; k < 3; ++k) {
          const double akp = A[k][pp], akq = A[k][qq];
          A[k][pp] = cs * akp - sn * akq;
          A[k][qq] = sn * akp + cs * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = A[pp][k], aqk = A[qq][k];
          A[pp][k] = cs * apk - sn * aqk;
          A[qq][k] = sn * apk + cs * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = V[k][pp], vkq = V[k][qq];
          V[k][pp] = cs * vkp - sn * vkq;
          V[k][qq] = sn * vkp + cs * vkq;
        }
      }
  }
  const double w[3] = double[3](A[0][0], A[1][1], A[2][2]);
  precise double smax = 0.0lf;
  for (int k = 0; k < 3; ++k) {
    precise double sv = sqrt(w[k] > 0.0lf ? w[k] : 0.0lf);
    smax = sv > smax ? sv : smax;
  }
  for (int a = 0; a < 3; ++a) x[a] = c[a];
  if (!(smax > 0.0lf)) return;
  precise double r[3] = double[3](b[0] - (m6[0] * c[0] + m6[1] * c[1] + m6[2] * c[2]),
                                  b[1] - (m6[1] * c[0] + m6[3] * c[1] + m6[4] * c[2]),
                                  b[2] - (m6[2] * c[0] + m6[4] * c[1] + m6[5] * c[2]));
  for (int k = 0; k < 3; ++k) {
    precise double sv = sqrt(w[k] > 0.0lf ? w[k] : 0.0lf);
    if (sv < 0.1lf * smax) continue;
    precise double proj = (V[0][k] * r[0] + V[1][k] * r[1] + V[2][k] * r[2]) / w[k];
    for (int a = 0; a < 3; ++a) x[a] = x[a] + V[a][k] * proj;
  }
}

double qef_error(in double q[14], in double x[3]) {
  precise double mx0 = q[0] * x[0] + q[1] * x[1] + q[2] * x[2];
  precise double mx1 = q[1] * x[0] + q[3] * x[1] + q[4] * x[2];
  precise double mx2 = q[2] * x[0] + q[4] * x[1] + q[5] * x[2];
  precise double quad = x[0] * mx0 + x[1] * mx1 + x[2] * mx2;
  precise double lin = x[0] * q[6] + x[1] * q[7] + x[2] * q[8];
  precise double e = quad - 2.0lf * lin + q[9];
  return e;
}

void main() {
  const uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (t >= p.n) return;
  const uint c = p.first + t;
  double q[14];
  for (uint k = 0u; k < 14u; ++k) q[k] = qef[14u * c + k];
  const double sp[3] = double[3](p.sx, p.sy, p.sz);
  precise double eps = 1e-4lf * p.size;
  const double cnt = q[13];
  precise double x[3] = double[3](0.0lf, 0.0lf, 0.0lf);
  if (cnt > 0.0lf) {
    precise double m[3];
    for (uint a = 0u; a < 3u; ++a) m[a] = q[10u + a] / cnt;
    precise double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = kMargin * p.size * sp[a];
      hi[a] = (1.0lf - kMargin) * p.size * sp[a];
    }
    const double m6[6] = double[6](q[0], q[1], q[2], q[3], q[4], q[5]);
    const double b3[3] = double[3](q[6], q[7], q[8]);
    double xf[3];
    solve_about(m6, b3, m, xf);
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && xf[a] >= lo[a] && xf[a] <= hi[a];
    for (int a = 0; a < 3; ++a) x[a] = xf[a];
    if (!inside) {
      precise double best[3] = double[3](m[0], m[1], m[2]);
      precise double best_e = 1e300lf;
      for (int code = 1; code < 27; ++code) {
        const int d[3] = int[3](code % 3, (code / 3) % 3, code / 9);
        precise double x0[3], mm[6], bb[3];
        for (int a = 0; a < 3; ++a) x0[a] = d[a] == 0 ? m[a] : (d[a] == 1 ? lo[a] : hi[a]);
        for (int k = 0; k < 6; ++k) mm[k] = q[k];
        for (int a = 0; a < 3; ++a) bb[a] = q[6 + a];
        for (int a = 0; a < 3; ++a) {
          if (d[a] == 0) continue;
          for (int f = 0; f < 3; ++f)
            if (d[f] == 0) bb[f] = bb[f] - mm[kSym[3 * f + a]] * x0[a];
        }
        for (int a = 0; a < 3; ++a) {
          if (d[a] == 0) continue;
          for (int f = 0; f < 3; ++f) mm[kSym[3 * a + f]] = 0.0lf;
          bb[a] = 0.0lf;
        }
        double xc[3];
        solve_about(mm, bb, x0, xc);
        bool ok = true;
        for (int a = 0; a < 3; ++a) {
          if (d[a] != 0) xc[a] = x0[a];
          ok = ok && xc[a] >= lo[a] && xc[a] <= hi[a];
        }
        if (!ok) continue;
        const double e = qef_error(q, xc);
        if (e < best_e) {
          best_e = e;
          for (int a = 0; a < 3; ++a) best[a] = xc[a];
        }
      }
      for (int a = 0; a < 3; ++a) x[a] = best[a];
    }
    for (uint a = 0u; a < 3u; ++a) x[a] = x[a] / sp[a];
  }
  precise double hi2 = p.size - eps;
  double o[3];
  for (uint a = 0u; a < 3u; ++a) {
    double v = x[a] < eps ? eps : x[a];
    v = v > hi2 ? hi2 : v;
    o[a] = v;
  }
  xo[c] = o[0];
  yo[c] = o[1];
  zo[c] = o[2];
}
