#include "adf/field/contraction.h"

#include <gtest/gtest.h>

#include <random>

namespace adf::field {
namespace {

TEST(Contraction, IdentityInsideUnitBoxAndCubeImage) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3f x(unit(rng), unit(rng), unit(rng));
    EXPECT_EQ(contract(x), x);
    // Far points land strictly inside [-2, 2]^3, the hash-grid input inside [0, 1]^3.
    const Eigen::Vector3f far = x * 1e5f;
    const Eigen::Vector3f u = contract(far);
    EXPECT_LT(inf_norm(u), 2.0f);
    const Eigen::Vector3f g = grid_coord_from_work(far);
    EXPECT_GE(g.minCoeff(), 0.0f);
    EXPECT_LE(g.maxCoeff(), 1.0f);
  }
}

TEST(Contraction, ContinuousAcrossTheUnitBoxAndAlongLines) {
  std::mt19937 rng(8);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3f dir(normal(rng), normal(rng), normal(rng));
    dir /= inf_norm(dir);  // on the unit box surface
    const Eigen::Vector3f inside = dir * (1.0f - 1e-5f), outside = dir * (1.0f + 1e-5f);
    // 1e-4: a 2e-5 step across the boundary, the contraction's stretch is <= 2 there.
    EXPECT_LT((contract(outside) - contract(inside)).norm(), 1e-4f);
  }
  // Along random lines the image moves by at most a small multiple of the step (no jumps).
  for (int line = 0; line < 50; ++line) {
    const Eigen::Vector3f o(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3f d = Eigen::Vector3f(normal(rng), normal(rng), normal(rng)).normalized();
    const float step = 1e-3f;
    Eigen::Vector3f prev = contract(o);
    for (int k = 1; k < 5000; ++k) {
      const Eigen::Vector3f u = contract(o + (static_cast<float>(k) * step) * d);
      // 3 * step: the Jacobian's spectral norm is below 3 everywhere (it is g I + rank one with
      // g <= 1 and the rank-one part <= 2 / m^2 * |x| ~ 2 / m).
      EXPECT_LT((u - prev).norm(), 3.0f * step);
      prev = u;
    }
  }
}

TEST(Contraction, InverseRoundTrips) {
  std::mt19937 rng(9);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> log_scale(-2.0f, 3.0f);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3f x =
        Eigen::Vector3f(normal(rng), normal(rng), normal(rng)) * std::pow(10.0f, log_scale(rng));
    const Eigen::Vector3f back = uncontract(contract(x));
    // float stores 2 - 1/m to 2.4e-7, so m comes back to a relative 2.4e-7 m: allow 1e-6 |x|^2,
    // plus 1e-5 |x| for the rounding of the direction.
    const float n = x.norm();
    EXPECT_LT((back - x).norm(), 1e-6f * n * n + 1e-5f * n + 1e-6f)
        << x.transpose();
  }
  std::uniform_real_distribution<float> cube(-1.999f, 1.999f);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3f u(cube(rng), cube(rng), cube(rng));
    // 1e-5: float rounding of u * m / mu and back, |u| <= 2.
    EXPECT_LT((contract(uncontract(u)) - u).norm(), 1e-5f);
  }
}

TEST(Contraction, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(10);
  std::normal_distribution<float> normal(0.0f, 3.0f);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3f x(normal(rng), normal(rng), normal(rng));
    const Eigen::Matrix3f jac = contract_jacobian(x);
    const float h = 1e-3f * std::max(1.0f, inf_norm(x));
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3f dx = Eigen::Vector3f::Zero();
      dx[a] = h;
      // Skip points whose difference stencil crosses the kink where the dominant axis changes.
      const auto dominant = [](const Eigen::Vector3f& p) {
        int k = 0;
        for (int b = 1; b < 3; ++b)
          if (std::abs(p[b]) > std::abs(p[k])) k = b;
        return k;
      };
      if (dominant(x + dx) != dominant(x - dx) || (inf_norm(x + dx) > 1) != (inf_norm(x - dx) > 1))
        continue;
      const Eigen::Vector3f fd = (contract(x + dx) - contract(x - dx)) / (2.0f * h);
      // 2e-3: central differences in float with a step of 1e-3 |x|_inf.
      EXPECT_LT((fd - jac.col(a)).norm(), 2e-3f) << x.transpose();
    }
    // The dominant axis is squeezed by exactly 1/m^2 beyond the unit box.
    if (inf_norm(x) > 1.0f) {
      int k = 0;
      for (int b = 1; b < 3; ++b)
        if (std::abs(x[b]) > std::abs(x[k])) k = b;
      EXPECT_NEAR(jac(k, k), contraction_radial_stretch(x), 1e-6f);  // 1e-6: float rounding
    }
  }
}

}  // namespace
}  // namespace adf::field
