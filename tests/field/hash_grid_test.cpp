#include "adf/field/hash_grid.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "adf/core/error.h"
#include "field_test_samples.h"
#include "test_fields.h"

namespace adf::field {
namespace {


std::vector<float> random_params(const ParamLayout& layout, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> p(static_cast<std::size_t>(layout.n_params()));
  for (float& v : p) v = u(rng);
  return p;
}

std::vector<float> soa_positions(const test::SampleSet& set) {
  std::vector<float> pos(3 * kBlockSize, 0.5f);
  for (std::size_t s = 0; s < set.positions.size() && s < std::size_t{kBlockSize}; ++s)
    for (int a = 0; a < 3; ++a) pos[static_cast<std::size_t>(a) * kBlockSize + s] = set.positions[s][a];
  return pos;
}

TEST(HashGrid, DefaultLevelsFollowTheGeometricSchedule) {
  const FieldConfig config;
  const ParamLayout layout = ParamLayout::build(config);
  ASSERT_EQ(layout.levels.size(), 16u);
  EXPECT_EQ(layout.levels.front().resolution, 16u);
  EXPECT_EQ(layout.levels.back().resolution, 2048u);
  std::int64_t offset = 0;
  for (const GridLevel& level : layout.levels) {
    const std::uint64_t side = level.resolution + 1u;
    EXPECT_EQ(level.dense, side * side * side <= (1u << 19));
    EXPECT_EQ(level.n_entries, level.dense ? side * side * side : (1u << 19));
    EXPECT_EQ(level.offset, offset);
    offset += std::int64_t{level.n_entries} * 2;
  }
  EXPECT_TRUE(layout.levels[0].dense);
  EXPECT_FALSE(layout.levels.back().dense);
  EXPECT_EQ(layout.n_grid_params, offset);
}

TEST(HashGrid, ConfigCheckNamesTheField) {
  FieldConfig c;
  c.n_features_per_level = 3;
  try {
    c.check();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("n_features_per_level"), std::string::npos);
  }
  c = FieldConfig{};
  c.scene_scale = -1.0;
  EXPECT_THROW(c.check(), InputError);
}

TEST(HashGrid, HashedIndexUsesTheInstantNgpPrimes) {
  GridLevel level;
  level.resolution = 1000;
  level.dense = false;
  level.n_entries = 1u << 19;
  const std::uint32_t x = 3, y = 5, z = 7;
  const std::uint32_t expected = (x ^ (y * 2654435761u) ^ (z * 805459861u)) % (1u << 19);
  EXPECT_EQ(grid_index(level, x, y, z), expected);
  level.hash_add_x = true;  // GridHash::AddX: x added, so x and x + 1 are neighbouring entries
  const std::uint32_t yz = (y * 2654435761u) ^ (z * 805459861u);
  EXPECT_EQ(grid_index(level, x, y, z), (x + yz) % (1u << 19));
  EXPECT_EQ(grid_index(level, x + 1, y, z), (grid_index(level, x, y, z) + 1) % (1u << 19));
  const std::uint32_t x_last = ((1u << 19) - 1 - yz) & ((1u << 19) - 1);  // its entry is the last
  EXPECT_EQ(grid_index(level, x_last, y, z), (1u << 19) - 1);
  EXPECT_EQ(grid_index(level, x_last + 1, y, z), 0u);  // wraps to the first
  level.hash_add_x = false;
  level.dense = true;
  level.resolution = 9;
  EXPECT_EQ(grid_index(level, x, y, z), x + 10 * y + 100 * z);
}

TEST(HashGrid, LayoutTakesTheConfiguredHash) {
  FieldConfig c;
  EXPECT_EQ(c.hash, GridHash::AddX);  // the default of new models
  for (const GridHash hash : {GridHash::AddX, GridHash::Xor}) {
    c.hash = hash;
    for (const GridLevel& level : ParamLayout::build(c).levels)
      EXPECT_EQ(level.hash_add_x, !level.dense && hash == GridHash::AddX);
  }
}

TEST(HashGrid, LatticePointsReturnTheirTableEntryExactly) {
  const FieldConfig config = adf::test::kernel_test_config();
  const ParamLayout layout = ParamLayout::build(config);
  const std::vector<float> params = random_params(layout, 7);
  std::vector<float> pos(3 * kBlockSize);
  const GridLevel& level = layout.levels[1];
  const auto n = static_cast<float>(level.resolution);
  for (int s = 0; s < kBlockSize; ++s) {
    // Integer lattice coordinates i / N, including the far face N / N.
    pos[static_cast<std::size_t>(s)] = static_cast<float>(s % (level.resolution + 1)) / n;
    pos[static_cast<std::size_t>(kBlockSize + s)] = static_cast<float>((s / 3) % (level.resolution + 1)) / n;
    pos[static_cast<std::size_t>(2 * kBlockSize + s)] = static_cast<float>((s / 7) % (level.resolution + 1)) / n;
  }
  std::vector<float> enc(static_cast<std::size_t>(config.encoding_dims()) * kBlockSize);
  hash_grid_encode_block(config, layout, params.data(), pos.data(), enc.data());
  for (int s = 0; s < kBlockSize; ++s) {
    std::uint32_t c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = static_cast<std::uint32_t>(std::lround(pos[static_cast<std::size_t>(a * kBlockSize + s)] * n));
    const std::uint32_t index = grid_index(level, c[0], c[1], c[2]);
    for (int f = 0; f < 2; ++f) {
      // 1e-6: x/N*N may round a hair off the lattice, moving weight ~1e-7 to a neighbour.
      EXPECT_NEAR(enc[static_cast<std::size_t>((2 + f) * kBlockSize + s)],
                  params[static_cast<std::size_t>(level.offset + index * 2 + f)], 1e-6)
          << "sample " << s;
    }
  }
}

// The encoding is linear in the table, so backward must be its exact adjoint:
// <encode(params), d> == <params, backward(d)>. Checks every level, dense and hashed.
TEST(HashGrid, BackwardIsTheAdjointOfForward) {
  for (const FieldConfig& config : {adf::test::kernel_test_config(), FieldConfig{}}) {
    const ParamLayout layout = ParamLayout::build(config);
    const std::vector<float> params = random_params(layout, 11);
    const test::SampleSet set = test::ray_samples(kBlockSize, 5);
    const std::vector<float> pos = soa_positions(set);
    const auto e_rows = static_cast<std::size_t>(config.encoding_dims());
    std::vector<float> enc(e_rows * kBlockSize), d_enc(e_rows * kBlockSize);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (float& v : d_enc) v = u(rng);
    hash_grid_encode_block(config, layout, params.data(), pos.data(), enc.data());
    std::vector<float> grad(static_cast<std::size_t>(layout.n_grid_params), 0.0f);
    std::vector<std::uint8_t> touched(static_cast<std::size_t>((layout.n_grid_params + 63) / 64), 0);
    hash_grid_backward_block(config, layout, pos.data(), kBlockSize, d_enc.data(), grad.data(), touched.data());
    for (int l = 0; l < config.n_levels; ++l) {
      const GridLevel& level = layout.levels[static_cast<std::size_t>(l)];
      double lhs = 0.0, rhs = 0.0, scale = 0.0;
      for (std::size_t r = 2 * static_cast<std::size_t>(l); r < 2 * static_cast<std::size_t>(l) + 2; ++r)
        for (std::size_t s = 0; s < kBlockSize; ++s) {
          lhs += static_cast<double>(enc[r * kBlockSize + s]) * static_cast<double>(d_enc[r * kBlockSize + s]);
          scale += std::abs(static_cast<double>(enc[r * kBlockSize + s]) * static_cast<double>(d_enc[r * kBlockSize + s]));
        }
      for (std::int64_t i = level.offset; i < level.offset + std::int64_t{level.n_entries} * 2; ++i) {
        rhs += static_cast<double>(params[static_cast<std::size_t>(i)]) * static_cast<double>(grad[static_cast<std::size_t>(i)]);
        if (grad[static_cast<std::size_t>(i)] != 0.0f) {
          EXPECT_EQ(touched[static_cast<std::size_t>(i >> 6)], 1);
        }
      }
      // 1e-5 of the absolute sum: float32 accumulation of 8 corners x 128 samples on both sides.
      EXPECT_NEAR(lhs, rhs, 1e-5 * scale) << "level " << l << (level.dense ? " dense" : " hashed");
    }
  }
}

TEST(HashGrid, BackwardScattersOnlyValidSamples) {
  const FieldConfig config = adf::test::kernel_test_config();
  const ParamLayout layout = ParamLayout::build(config);
  const test::SampleSet set = test::ray_samples(kBlockSize, 9);
  const std::vector<float> pos = soa_positions(set);
  std::vector<float> d_enc(static_cast<std::size_t>(config.encoding_dims()) * kBlockSize, 1.0f);
  std::vector<std::uint8_t> touched(static_cast<std::size_t>((layout.n_grid_params + 63) / 64), 0);
  std::vector<float> grad_none(static_cast<std::size_t>(layout.n_grid_params), 0.0f);
  hash_grid_backward_block(config, layout, pos.data(), 0, d_enc.data(), grad_none.data(), touched.data());
  for (float g : grad_none) ASSERT_EQ(g, 0.0f);
  for (std::uint8_t t : touched) ASSERT_EQ(t, 0);
  std::vector<float> grad(static_cast<std::size_t>(layout.n_grid_params), 0.0f);
  hash_grid_backward_block(config, layout, pos.data(), 5, d_enc.data(), grad.data(), touched.data());
  // With d_enc = 1 the weights of a sample sum to one per level and feature: 5 samples x 4 levels x 2.
  double total = 0.0;
  for (float g : grad) total += static_cast<double>(g);
  EXPECT_NEAR(total, 5.0 * 4 * 2, 1e-4);  // 1e-4: float sums of 320 weights
}

// ---- fp16 tables ----------------------------------------------------------------------------

// Ray samples plus positions that exercise the clamps: the faces, lattice points of the
// power-of-two levels, and a hair outside [0, 1] (clamped to the first / last cell).
std::vector<float> clamp_test_positions(std::uint32_t seed) {
  std::vector<float> pos = soa_positions(test::ray_samples(kBlockSize, seed));
  const float edge[] = {0.0f, 1.0f, -1e-3f, 1.001f, 0.5f, 1.0f - 1e-7f, 0.25f, 0.125f};
  for (int s = 3; s < 27; ++s)
    for (int a = 0; a < 3; ++a) pos[static_cast<std::size_t>(a * kBlockSize + s)] = edge[(s + 3 * a) % 8];
  return pos;
}

std::vector<std::uint32_t> packed(const ParamLayout& layout, const std::vector<float>& params) {
  std::vector<std::uint32_t> table(static_cast<std::size_t>(layout.n_grid_params / 2 + kHalfTablePadding));
  hash_grid_pack_half(layout, params.data(), table.data());
  return table;
}

// The fast conversions (F16C on this build when __F16C__) and the plain bit conversions used
// without it must agree: every binary16 value, and floats at and around every rounding boundary.
TEST(HashGrid, HalfConversionsAgreeWithTheBitConversions) {
  for (std::uint32_t h = 0; h < 65536; ++h) {
    const auto hh = static_cast<std::uint16_t>(h);
    const float fast = float_from_half(hh), bits = float_from_half_bits(hh);
    if (std::isnan(bits)) {
      ASSERT_TRUE(std::isnan(fast)) << h;  // NaN payloads may be quieted: only NaN-ness is specified
      continue;
    }
    ASSERT_EQ(std::bit_cast<std::uint32_t>(fast), std::bit_cast<std::uint32_t>(bits)) << h;
    ASSERT_EQ(half_from_float_bits(bits), hh) << h;  // every binary16 converts back exactly
    ASSERT_EQ(half_from_float(bits), hh) << h;
  }
  std::vector<float> probes = {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                               65504.0f, 65519.99f, 65520.0f, 1e30f, 0x1p-25f, 0x1.000002p-25f, 0x1p-26f,
                               std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::quiet_NaN()};
  for (std::uint32_t h = 0; h < 0x7c00; ++h) {  // midpoints between consecutive positive halves, +-1 ulp
    const float lo = float_from_half_bits(static_cast<std::uint16_t>(h));
    const float hi = float_from_half_bits(static_cast<std::uint16_t>(h + 1));
    const float mid = 0.5f * (lo + hi);  // exact: both have at most 11 significant bits
    for (const float x : {mid, std::nextafter(mid, 0.0f), std::nextafter(mid, 1e9f), lo})
      for (const float sx : {x, -x}) probes.push_back(sx);
  }
  std::mt19937 rng(19);
  std::uniform_int_distribution<std::uint32_t> any_bits;
  for (int i = 0; i < 200000; ++i) probes.push_back(std::bit_cast<float>(any_bits(rng)));
  int bad = 0;
  for (const float x : probes) {
    const std::uint16_t fast = half_from_float(x), bits = half_from_float_bits(x);
    const bool both_nan = std::isnan(x) && (fast & 0x7fffu) > 0x7c00u && (bits & 0x7fffu) > 0x7c00u;
    if (fast != bits && !both_nan && ++bad <= 5)
      ADD_FAILURE() << "x " << x << " (bits " << std::bit_cast<std::uint32_t>(x) << "): fast " << fast << " bits " << bits;
  }
  EXPECT_EQ(bad, 0);
}

TEST(HashGrid, PackHalfPutsFeatureZeroInTheLowBits) {
  const FieldConfig config = adf::test::kernel_test_config();
  const ParamLayout layout = ParamLayout::build(config);
  const std::vector<float> params = random_params(layout, 13);
  const std::vector<std::uint32_t> table = packed(layout, params);
  for (std::size_t e = 0; e < static_cast<std::size_t>(layout.n_grid_params / 2); ++e) {
    ASSERT_EQ(table[e] & 0xffffu, half_from_float(params[2 * e]));
    ASSERT_EQ(table[e] >> 16, half_from_float(params[2 * e + 1]));
  }
}

// The fp16 kernel against a plain loop over cell_corners() on the same fp16 table.
// Every kernel path: the small test config (dense and hashed levels) and the default, each with
// both hashes (AddX: paired 64-bit gathers; Xor: one gather a corner).
std::vector<FieldConfig> kernel_configs() {
  std::vector<FieldConfig> out;
  for (FieldConfig c : {adf::test::kernel_test_config(), FieldConfig{}})
    for (const GridHash hash : {GridHash::AddX, GridHash::Xor}) {
      c.hash = hash;
      out.push_back(c);
    }
  return out;
}

TEST(HashGrid, HalfKernelMatchesScalarReferenceOnTheSameTable) {
  for (const FieldConfig& config : kernel_configs()) {
    const ParamLayout layout = ParamLayout::build(config);
    const std::vector<std::uint32_t> table = packed(layout, random_params(layout, 15));
    const std::vector<float> pos = clamp_test_positions(17);
    std::vector<float> enc(static_cast<std::size_t>(config.encoding_dims()) * kBlockSize);
    hash_grid_encode_block_half(config, layout, table.data(), pos.data(), enc.data());
    for (int l = 0; l < config.n_levels; ++l) {
      const GridLevel& level = layout.levels[static_cast<std::size_t>(l)];
      const std::uint32_t* t = table.data() + level.offset / 2;
      for (int s = 0; s < kBlockSize; ++s) {
        const CellCorners c = cell_corners(level, pos[static_cast<std::size_t>(s)],
                                           pos[static_cast<std::size_t>(kBlockSize + s)],
                                           pos[static_cast<std::size_t>(2 * kBlockSize + s)]);
        float ref[2] = {0.0f, 0.0f};
        for (int k = 0; k < 8; ++k) {
          ref[0] += c.weight[k] * float_from_half(static_cast<std::uint16_t>(t[c.index[k]] & 0xffffu));
          ref[1] += c.weight[k] * float_from_half(static_cast<std::uint16_t>(t[c.index[k]] >> 16));
        }
        for (int f = 0; f < 2; ++f)
          // 1e-6: same weights and entries; only the float summation differs (FMA vs multiply
          // then add, 8 terms of |w v| <= 1 summing to <= 1: <= 8 roundings of 2^-24 = 4.8e-7).
          ASSERT_NEAR(enc[static_cast<std::size_t>((2 * l + f) * kBlockSize + s)], ref[f], 1e-6)
              << "level " << l << " feature " << f << " sample " << s;
      }
    }
  }
}

// fp16 against fp32 encoding of the same parameters: each entry is rounded with relative error
// <= 2^-11 (round to nearest, 11-bit significand; values here are >= 2^-14 or contribute an
// absolute error <= 2^-25), and the trilinear weights are >= 0 and sum to 1, so per feature
// |half - fp32| <= 2^-11 * max |entry| plus the float rounding of both sums. A wrong cell
// (a clamp differing from the fp32 kernel's) would give errors of order max |entry| = 1.
TEST(HashGrid, HalfEncodingIsWithinTheFp16RoundingOfTheFp32Encoding) {
  for (const FieldConfig& config : kernel_configs()) {
    const ParamLayout layout = ParamLayout::build(config);
    const std::vector<float> params = random_params(layout, 21);  // uniform in [-1, 1]
    const std::vector<std::uint32_t> table = packed(layout, params);
    const std::vector<float> pos = clamp_test_positions(23);
    const std::size_t n = static_cast<std::size_t>(config.encoding_dims()) * kBlockSize;
    std::vector<float> enc32(n), enc16(n);
    hash_grid_encode_block(config, layout, params.data(), pos.data(), enc32.data());
    hash_grid_encode_block_half(config, layout, table.data(), pos.data(), enc16.data());
    double max_diff = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = std::abs(static_cast<double>(enc16[i]) - static_cast<double>(enc32[i]));
      max_diff = std::max(max_diff, d);
      // 2^-11 * max |entry| (= 1) + 2e-6: the two float sums of 8 terms, <= 8 roundings each.
      ASSERT_LE(d, 0x1p-11 + 2e-6) << "row " << i / kBlockSize << " sample " << i % kBlockSize;
    }
    EXPECT_GT(max_diff, 0.0);  // the tables really differ: the fp16 kernel read the fp16 table
  }
}

// AddX's x + 1 corner wraps to entry 0 when the x corner's entry is the level's last (the paired
// load then read the next level's first entry): cells placed exactly there, in every hashed
// level of the default config, must still match the scalar reference.
TEST(HashGrid, HalfKernelWrapsTheXNeighbourOfTheLastEntry) {
  FieldConfig config;
  config.hash = GridHash::AddX;
  const ParamLayout layout = ParamLayout::build(config);
  const std::vector<std::uint32_t> table = packed(layout, random_params(layout, 31));
  int checked = 0, levels_checked = 0;
  for (int l = 0; l < config.n_levels; ++l) {
    const GridLevel& level = layout.levels[static_cast<std::size_t>(l)];
    if (level.dense) continue;
    std::vector<float> pos = clamp_test_positions(33);
    int placed = 0;
    const std::uint32_t mask = level.n_entries - 1;
    for (std::uint32_t y = 0; y < level.resolution && placed < kBlockSize; ++y)
      for (std::uint32_t z = 0; z < level.resolution && placed < kBlockSize; ++z) {
        const std::uint32_t x = (mask - ((y * 2654435761u) ^ (z * 805459861u))) & mask;
        if (x > level.resolution - 1) continue;  // the cell must exist: x <= N - 1
        ASSERT_EQ(grid_index(level, x, y, z), mask);
        const float n = static_cast<float>(level.resolution);
        pos[static_cast<std::size_t>(placed)] = (static_cast<float>(x) + 0.25f) / n;
        pos[static_cast<std::size_t>(kBlockSize + placed)] = (static_cast<float>(y) + 0.5f) / n;
        pos[static_cast<std::size_t>(2 * kBlockSize + placed)] = (static_cast<float>(z) + 0.75f) / n;
        ++placed;
      }
    if (placed == 0) continue;  // coarse hashed levels have few cells: none may land there
    ++levels_checked;
    std::vector<float> enc(static_cast<std::size_t>(config.encoding_dims()) * kBlockSize);
    hash_grid_encode_block_half(config, layout, table.data(), pos.data(), enc.data());
    const std::uint32_t* t = table.data() + level.offset / 2;
    for (int s = 0; s < placed; ++s) {
      const CellCorners c =
          cell_corners(level, pos[static_cast<std::size_t>(s)], pos[static_cast<std::size_t>(kBlockSize + s)],
                       pos[static_cast<std::size_t>(2 * kBlockSize + s)]);
      EXPECT_EQ(c.index[0], mask);
      EXPECT_EQ(c.index[1], 0u);
      float ref = 0.0f;
      for (int k = 0; k < 8; ++k)
        ref += c.weight[k] * float_from_half(static_cast<std::uint16_t>(t[c.index[k]] & 0xffffu));
      // 1e-6: as HalfKernelMatchesScalarReferenceOnTheSameTable.
      ASSERT_NEAR(enc[static_cast<std::size_t>(2 * l * kBlockSize + s)], ref, 1e-6)
          << "level " << l << " sample " << s;
      ++checked;
    }
  }
  EXPECT_GE(levels_checked, 8) << checked << " samples";  // the finer hashed levels have many such cells
}

}  // namespace
}  // namespace adf::field
