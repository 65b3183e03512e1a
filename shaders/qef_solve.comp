// qef_solve: per cell, the QEF minimiser (truncated pseudo-inverse around the mass point, mass
// point fall-back outside the cell, clamp into it). Twin of ivmesh::ref::qef_solve_one
// (src/octree/ref/qef_solve.cpp): the same Jacobi sweeps in the same order, `precise` doubles.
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
} p;

void main() {
  const uint c = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (c >= p.n) return;
  double q[14];
  for (uint k = 0u; k < 14u; ++k) q[k] = qef[14u * c + k];
  const double sp[3] = double[3](p.sx, p.sy, p.sz);
  precise double eps = 1e-4lf * p.size;
  const double cnt = q[13];
  precise double x[3] = double[3](0.0lf, 0.0lf, 0.0lf);
  precise double m[3] = double[3](0.0lf, 0.0lf, 0.0lf);
  if (cnt > 0.0lf) {
    for (uint a = 0u; a < 3u; ++a) m[a] = q[10u + a] / cnt;
    precise double A[3][3] = double[3][3](double[3](q[0], q[1], q[2]), double[3](q[1], q[3], q[4]),
                                          double[3](q[2], q[4], q[5]));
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
    for (uint a = 0u; a < 3u; ++a) x[a] = m[a];
    if (smax > 0.0lf) {
      precise double r[3] = double[3](q[6] - (q[0] * m[0] + q[1] * m[1] + q[2] * m[2]),
                                      q[7] - (q[1] * m[0] + q[3] * m[1] + q[4] * m[2]),
                                      q[8] - (q[2] * m[0] + q[4] * m[1] + q[5] * m[2]));
      for (int k = 0; k < 3; ++k) {
        precise double sv = sqrt(w[k] > 0.0lf ? w[k] : 0.0lf);
        if (sv < 0.1lf * smax) continue;
        precise double proj = (V[0][k] * r[0] + V[1][k] * r[1] + V[2][k] * r[2]) / w[k];
        for (int a = 0; a < 3; ++a) x[a] = x[a] + V[a][k] * proj;
      }
    }
    bool inside = true;
    for (uint a = 0u; a < 3u; ++a) {
      x[a] = x[a] / sp[a];
      inside = inside && x[a] >= 0.0lf && x[a] <= p.size;
    }
    if (!inside)
      for (uint a = 0u; a < 3u; ++a) x[a] = m[a] / sp[a];
  }
  precise double hi = p.size - eps;
  double o[3];
  for (uint a = 0u; a < 3u; ++a) {
    double v = x[a] < eps ? eps : x[a];
    v = v > hi ? hi : v;
    o[a] = v;
  }
  xo[c] = o[0];
  yo[c] = o[1];
  zo[c] = o[2];
}
