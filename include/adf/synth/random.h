#pragma once
// A small, fully specified random generator (splitmix64) so that a seed gives the same scene
// with every compiler and standard library (std:: distributions are implementation-defined).
#include <cmath>
#include <cstdint>
#include <numbers>

namespace adf {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Hash of several integers (e.g. seed, view, row, column) into one stream seed.
inline std::uint64_t hash_combine(std::uint64_t a, std::uint64_t b) { return splitmix64(a ^ (splitmix64(b) + 0x632BE59BD9B4E019ull)); }

class SynthRng {
 public:
  explicit SynthRng(std::uint64_t seed) : state_(splitmix64(seed)) {}
  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int below(int n) { return static_cast<int>(uniform() * n); }  // [0, n)
  // Uniform on the unit sphere.
  void unit_vector(double& x, double& y, double& z) {
    const double cos_theta = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2.0 * std::numbers::pi);
    const double sin_theta = std::sqrt(1.0 - cos_theta * cos_theta);
    x = sin_theta * std::cos(phi);
    y = sin_theta * std::sin(phi);
    z = cos_theta;
  }

 private:
  std::uint64_t state_;
};

}  // namespace adf
