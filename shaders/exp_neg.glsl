// exp_neg(x) = e^(−x) for x ≥ 0 and flush_tiny(v): the GLSL text of src/preprocess/ref/exp_neg.hpp
// (why and how there), the same operations in the same order, every result `precise` (no FMA
// contraction). Included by bilateral.comp and diffusion.comp (GL_GOOGLE_include_directive).

const float kExpNegCut = 16.0;
const float kTiny = 1e-28;

float flush_tiny(float v) { return abs(v) < kTiny ? 0.0 : v; }

float exp_neg(float x) {
  const float xc = x < kExpNegCut ? x : kExpNegCut;
  precise float t = xc * 1.44269502;
  const int n = int(t);
  precise float f = t - float(n);
  precise float p = -1.52527336e-05;
  p = p * f + 0.000154035297;
  p = p * f + -0.00133335579;
  p = p * f + 0.00961812865;
  p = p * f + -0.0555041097;
  p = p * f + 0.240226507;
  p = p * f + -0.693147182;
  p = p * f + 1.0;
  const float scale = intBitsToFloat((127 - n) << 23);
  precise float r = p * scale;
  return x < kExpNegCut ? r : 0.0;
}
