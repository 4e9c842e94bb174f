#pragma once
// Sizes of the Instant-NGP radiance field (hash encoding + density MLP + colour MLP) and the
// parameter layout derived from them.
//
// Parameters live in one contiguous float vector:
//   [grid level 0 | ... | grid level L-1 | density W0 | density W1 | ... | colour W0 | ...]
// Grid level l holds entries_l = min(T, (N_l+1)^3) entries of F floats ([entry][feature]).
// MLP weight matrices are row-major [out][in] (no biases, as tiny-cuda-nn's FullyFusedMLP).
#include <cstdint>
#include <vector>

namespace adf::field {

// Samples per kernel block: activations are stored [neuron][kBlockSize] so inner loops run
// over samples in SIMD lanes. Multiple of 16 (two 8-wide vectors per register tile).
inline constexpr int kBlockSize = 128;

// How hashed levels index their entries. AddX: (x + ((y * pi_2) ^ (z * pi_3))) mod T, so the
// corners x and x + 1 of a cell are adjacent entries (mod T) and one 64-bit load fetches both;
// Xor: Instant-NGP's (x ^ (y * pi_2) ^ (z * pi_3)) mod T, what models trained before AddX used.
// Both spread (y, z) alike and keep x's low bits; only the pairing of x-neighbours differs.
enum class GridHash : std::uint8_t { Xor, AddX };

struct FieldConfig {
  int n_levels = 16;               // L
  int n_features_per_level = 2;    // F: 1, 2, 4 or 8
  int log2_hashmap_size = 19;      // T = 2^19 entries per level
  GridHash hash = GridHash::AddX;  // of the hashed levels (checkpoints without it: Xor)
  int base_resolution = 16;        // N_min
  double finest_resolution_base = 2048.0;  // N_max = finest_resolution_base * scene_scale
  double scene_scale = 1.0;
  int density_hidden_width = 64;
  int density_hidden_layers = 1;
  int geo_feature_dims = 16;       // density MLP outputs; output 0 is log-density
  int color_hidden_width = 64;
  int color_hidden_layers = 2;
  int sh_degree = 4;               // number of SH bands: degree 4 -> 16 coefficients
  std::uint64_t seed = 1337;

  // Throws adf::InputError naming the field when a size is out of range.
  void check() const;

  double finest_resolution() const { return finest_resolution_base * scene_scale; }
  int encoding_dims() const { return n_levels * n_features_per_level; }
  int sh_dims() const { return sh_degree * sh_degree; }
  int color_input_dims() const { return geo_feature_dims + sh_dims(); }
  std::uint32_t hashmap_size() const { return std::uint32_t{1} << log2_hashmap_size; }
};

struct GridLevel {
  std::uint32_t resolution = 0;   // N_l: the level has (N_l+1)^3 lattice vertices
  bool dense = false;             // (N_l+1)^3 <= T: direct indexing, no hash
  bool hash_add_x = false;        // hashed with GridHash::AddX (false: Xor, or dense)
  std::uint32_t n_entries = 0;    // min(T, (N_l+1)^3)
  std::int64_t offset = 0;        // first float of this level in the parameter vector
};

struct MatrixLayout {
  int rows = 0;                   // fan_out
  int cols = 0;                   // fan_in
  std::int64_t offset = 0;        // first float in the parameter vector
  std::int64_t size() const { return std::int64_t{rows} * cols; }
};

// Offsets of every parameter group. Built from a checked FieldConfig.
struct ParamLayout {
  std::vector<GridLevel> levels;
  std::vector<MatrixLayout> density_layers;  // density_hidden_layers + 1 matrices
  std::vector<MatrixLayout> color_layers;    // color_hidden_layers + 1 matrices
  std::int64_t n_grid_params = 0;            // grid floats, starting at offset 0
  std::int64_t n_mlp_params = 0;             // MLP floats, starting at n_grid_params
  std::int64_t n_params() const { return n_grid_params + n_mlp_params; }
  int max_width = 0;                         // widest activation row count of any layer

  static ParamLayout build(const FieldConfig& config);
};

// Resolution of level l: floor(N_min * b^l), b = exp((ln N_max - ln N_min) / (L - 1)).
std::uint32_t level_resolution(const FieldConfig& config, int level);

}  // namespace adf::field
