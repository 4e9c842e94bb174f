#pragma once
// Real spherical harmonics of a unit view direction, degree 4 (16 coefficients), with the
// constants and signs of tiny-cuda-nn's SphericalHarmonics encoding. instant-ngp feeds that
// encoding (d + 1) / 2 and it maps back with 2 v - 1, so the net input is the unit direction
// itself, which is what this function takes. The direction is not re-normalised.

namespace adf::field {

inline constexpr int kShCoefficients = 16;

// out[k * stride] = Y_k(x, y, z), k < 16.
template <typename Real>
inline void sh_encode_deg4(Real x, Real y, Real z, Real* out, int stride) {
  const Real xy = x * y, xz = x * z, yz = y * z, x2 = x * x, y2 = y * y, z2 = z * z;
  out[0 * stride] = Real(0.28209479177387814);
  out[1 * stride] = Real(-0.48860251190291987) * y;
  out[2 * stride] = Real(0.48860251190291987) * z;
  out[3 * stride] = Real(-0.48860251190291987) * x;
  out[4 * stride] = Real(1.0925484305920792) * xy;
  out[5 * stride] = Real(-1.0925484305920792) * yz;
  out[6 * stride] = Real(0.94617469575755997) * z2 - Real(0.31539156525251999);
  out[7 * stride] = Real(-1.0925484305920792) * xz;
  out[8 * stride] = Real(0.54627421529603959) * x2 - Real(0.54627421529603959) * y2;
  out[9 * stride] = Real(0.59004358992664352) * y * (Real(-3) * x2 + y2);
  out[10 * stride] = Real(2.8906114426405538) * xy * z;
  out[11 * stride] = Real(0.45704579946446572) * y * (Real(1) - Real(5) * z2);
  out[12 * stride] = Real(0.3731763325901154) * z * (Real(5) * z2 - Real(3));
  out[13 * stride] = Real(0.45704579946446572) * x * (Real(1) - Real(5) * z2);
  out[14 * stride] = Real(1.4453057213202769) * z * (x2 - y2);
  out[15 * stride] = Real(0.59004358992664352) * x * (-x2 + Real(3) * y2);
}

}  // namespace adf::field
