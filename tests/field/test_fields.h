#pragma once
// Small field configurations shared by the field tests.
#include <cstdint>

#include "adf/field/field_config.h"

namespace adf::test {

// L=4, T=2^10, N = 4, 8, 16, 32: levels 0-1 dense, 2-3 hashed. Kernel and renderer tests on it
// run in milliseconds and still cover both kinds of level.
inline field::FieldConfig kernel_test_config(std::uint64_t seed = 42) {
  field::FieldConfig c;
  c.n_levels = 4;
  c.log2_hashmap_size = 10;
  c.base_resolution = 4;
  c.finest_resolution_base = 32.0;
  c.seed = seed;
  return c;
}

// L=8, T=2^15, finest 256: enough to learn test::make_analytic_scene's sphere in a few hundred
// steps, small enough to train in seconds.
inline field::FieldConfig trainable_test_config() {
  field::FieldConfig c;
  c.n_levels = 8;
  c.log2_hashmap_size = 15;
  c.finest_resolution_base = 256.0;
  return c;
}

}  // namespace adf::test
