#pragma once
// Seeded sample positions/directions for the field tests: points along random rays through
// [0,1]^3 (realistic locality), plus a few exact corner cases.
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

namespace adf::field::test {

struct SampleSet {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> dirs;
};

inline SampleSet ray_samples(int n, std::uint32_t seed, int samples_per_ray = 24) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  SampleSet set;
  Eigen::Vector3f origin = Eigen::Vector3f::Zero(), dir = Eigen::Vector3f::UnitZ();
  for (int i = 0; i < n; ++i) {
    if (i % samples_per_ray == 0) {
      origin = Eigen::Vector3f(u01(rng), u01(rng), u01(rng));
      dir = Eigen::Vector3f(gauss(rng), gauss(rng), gauss(rng)).normalized();
    }
    const float t = 0.02f * static_cast<float>(i % samples_per_ray);
    Eigen::Vector3f p = origin + t * dir;
    for (int a = 0; a < 3; ++a) p[a] = p[a] - std::floor(p[a]);  // wrap into [0, 1)
    set.positions.push_back(p);
    set.dirs.push_back(dir);
  }
  if (n >= 3) {  // exact boundary cases: the far corner, the origin, a lattice-aligned point
    set.positions[0] = Eigen::Vector3f(1.0f, 1.0f, 1.0f);
    set.positions[1] = Eigen::Vector3f(0.0f, 0.0f, 0.0f);
    set.positions[2] = Eigen::Vector3f(0.5f, 0.25f, 0.75f);
  }
  return set;
}

}  // namespace adf::field::test
