#pragma once
// Scene contraction (mip-NeRF 360, L-infinity variant as nerfstudio's SceneContraction):
//
//   contract(x) = x                          if |x|_inf <= 1
//               = (2 - 1/|x|_inf) x/|x|_inf  otherwise
//
// maps all of the working frame (core/normalization.h: region of interest in the unit ball,
// cameras at distance <= 1) into the cube [-2, 2]^3; the hash grid reads
// u_grid = (contract(x) / 2 + 1) / 2 in [0, 1]^3.
//
// Why the L-infinity norm rather than the Euclidean one:
//  - the image of R^3 is the whole cube [-2,2]^3, so every occupancy cell and every hash-grid
//    vertex is reachable (the Euclidean ball of radius 2 fills only 52% of its bounding cube);
//  - the identity region [-1,1]^3 is a block of whole occupancy cells (cells 32..95 of 128 a
//    side), so inside it a ray is a straight line through a uniform grid and empty-space
//    skipping is an exact 3D DDA (ray_marcher.h);
//  - the region of interest (the unit ball) lies inside the identity region either way.
// The contracted cube replaces instant-ngp's cascades of growing boxes: one grid covers all
// distances, with cells whose working-frame size grows like |x|_inf^2 beyond the unit box.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace adf::field {

inline constexpr float kContractedHalfExtent = 2.0f;  // contract(R^3) = [-2, 2]^3

inline float inf_norm(const Eigen::Vector3f& x) {
  return std::max({std::abs(x.x()), std::abs(x.y()), std::abs(x.z())});
}

// Working frame -> contracted cube [-2, 2]^3. Continuous, bijective onto the open cube.
inline Eigen::Vector3f contract(const Eigen::Vector3f& x_work) {
  const float m = inf_norm(x_work);
  if (m <= 1.0f) return x_work;
  return ((2.0f - 1.0f / m) / m) * x_work;
}

// Contracted cube -> working frame (inverse of contract). |u|_inf is clamped to 2 - 1e-6 so
// the boundary of the cube maps to a finite point (|x|_inf <= 1e6).
Eigen::Vector3f uncontract(const Eigen::Vector3f& u_contracted);

// d contract / d x at x_work (row i = d u_i / d x).
Eigen::Matrix3f contract_jacobian(const Eigen::Vector3f& x_work);

// Smallest stretch of the contraction at x: 1 inside the unit box, 1/|x|_inf^2 beyond (the
// rate along the dominant axis; the tangential rate (2|x|-1)/|x|^2 is larger). A step dt in the
// working frame moves the contracted point by at least radial_stretch * dt along that axis.
inline float contraction_radial_stretch(const Eigen::Vector3f& x_work) {
  const float m = std::max(inf_norm(x_work), 1.0f);
  return 1.0f / (m * m);
}

// Hash-grid input in [0, 1]^3.
inline Eigen::Vector3f grid_coord_from_contracted(const Eigen::Vector3f& u_contracted) {
  return (u_contracted * (0.5f / kContractedHalfExtent)).array() + 0.5f;
}
inline Eigen::Vector3f grid_coord_from_work(const Eigen::Vector3f& x_work) {
  return grid_coord_from_contracted(contract(x_work));
}

}  // namespace adf::field
