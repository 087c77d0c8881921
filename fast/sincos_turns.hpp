// sin(2 pi t) and cos(2 pi t) for an angle t in turns, branch-free so that a loop over points
// vectorises (fast/direct_sum.cpp). Accurate to a few units in the last place of 1 (|error| <=
// 4e-16 absolute, checked against long-double sin/cos in tests/test_structure_factor.cpp) for any
// |t| < 2^50.
//
// Reduction, all steps exact in binary floating point:
//   t <- t - round(t)            in [-1/2, 1/2]          (round by the 1.5 * 2^52 shift)
//   u = 4 t, k = round(u)        k in {-2, ..., 2} quarter turns
//   r = u - k                    in [-1/2, 1/2]          (exact: u and k are within a factor 2)
// then 2 pi t = k pi/2 + x with x = (pi/2) r in [-pi/4, pi/4] (one rounding), and
//   sin x, cos x by their Taylor series through x^17 and x^16: the first omitted terms,
//   (pi/4)^19/19! = 8e-20 and (pi/4)^18/18! = 2e-18, are far below one ulp.
// The quadrant k maps (sin x, cos x) to (sin, cos) of 2 pi t:
//   k = 0: ( s,  c)   k = 1: ( c, -s)   k = -1: (-c,  s)   k = +-2: (-s, -c).
#pragma once

namespace jampack::fast {

// Nearest integer of |v| < 2^51 (ties either way), as a double: adding and removing 1.5 * 2^52
// leaves no fraction bits. Needs IEEE evaluation (no -ffast-math, which jampack never uses).
inline double round_by_shift(double v) {
  constexpr double shift = 6755399441055744.0;  // 1.5 * 2^52
  return (v + shift) - shift;
}

inline void sincos_turns(double t, double& sin_out, double& cos_out) {
  t -= round_by_shift(t);
  const double u = 4.0 * t;
  const double k = round_by_shift(u);
  const double x = 1.5707963267948966 * (u - k);  // pi/2 * r
  const double x2 = x * x;
  // 1/n! for the odd (sine) and even (cosine) terms, rounded to double.
  double s = 2.8114572543455206e-15;             // 1/17!
  s = s * x2 - 7.6471637318198164e-13;           // -1/15!
  s = s * x2 + 1.6059043836821613e-10;           // 1/13!
  s = s * x2 - 2.5052108385441720e-08;           // -1/11!
  s = s * x2 + 2.7557319223985893e-06;           // 1/9!
  s = s * x2 - 1.9841269841269841e-04;           // -1/7!
  s = s * x2 + 8.3333333333333332e-03;           // 1/5!
  s = s * x2 - 1.6666666666666666e-01;           // -1/3!
  s = x + x * x2 * s;
  double c = 1.5619206968586225e-16;             // 1/18!
  c = c * x2 - 4.7794773323873853e-14;           // -1/16!
  c = c * x2 + 1.1470745597729725e-11;           // 1/14!
  c = c * x2 - 2.0876756987868099e-09;           // -1/12!
  c = c * x2 + 2.7557319223985888e-07;           // 1/10!
  c = c * x2 - 2.4801587301587302e-05;           // -1/8!
  c = c * x2 + 1.3888888888888889e-03;           // 1/6!
  c = c * x2 - 4.1666666666666664e-02;           // -1/4!
  c = c * x2 + 0.5;                              // ... + 1/2! (sign below)
  c = 1.0 - x2 * c;
  const bool swap = k == 1.0 || k == -1.0;
  const double sv = swap ? c : s, cv = swap ? s : c;
  sin_out = (k < -0.5 || k > 1.5) ? -sv : sv;  // k = -2, -1, 2
  cos_out = (k > 0.5 || k < -1.5) ? -cv : cv;  // k = 1, 2, -2
}

}  // namespace jampack::fast
