#include "adf/field/field_config.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "adf/core/error.h"

namespace adf::field {
namespace {

void require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw_input_error("FieldConfig", field, what);
}

}  // namespace

void FieldConfig::check() const {
  require(n_levels >= 1 && n_levels <= 32, "n_levels", "expected 1..32, got " + std::to_string(n_levels));
  require(n_features_per_level == 1 || n_features_per_level == 2 || n_features_per_level == 4 ||
              n_features_per_level == 8,
          "n_features_per_level", "expected 1, 2, 4 or 8, got " + std::to_string(n_features_per_level));
  require(log2_hashmap_size >= 4 && log2_hashmap_size <= 24, "log2_hashmap_size",
          "expected 4..24, got " + std::to_string(log2_hashmap_size));
  require(base_resolution >= 2, "base_resolution", "expected >= 2, got " + std::to_string(base_resolution));
  require(scene_scale > 0.0 && std::isfinite(scene_scale), "scene_scale", "expected a positive finite scale");
  require(std::isfinite(finest_resolution()) && finest_resolution() >= base_resolution &&
              finest_resolution() <= 1 << 20,
          "finest_resolution_base",
          "expected base_resolution <= finest_resolution_base * scene_scale <= 2^20, got " +
              std::to_string(finest_resolution()));
  require(density_hidden_width >= 1 && density_hidden_width <= 1024, "density_hidden_width", "expected 1..1024");
  require(density_hidden_layers >= 1 && density_hidden_layers <= 8, "density_hidden_layers", "expected 1..8");
  require(geo_feature_dims >= 1 && geo_feature_dims <= 1024, "geo_feature_dims", "expected 1..1024");
  require(color_hidden_width >= 1 && color_hidden_width <= 1024, "color_hidden_width", "expected 1..1024");
  require(color_hidden_layers >= 1 && color_hidden_layers <= 8, "color_hidden_layers", "expected 1..8");
  require(sh_degree == 4, "sh_degree", "only degree 4 (16 coefficients) is implemented, got " +
                                           std::to_string(sh_degree));
}

std::uint32_t level_resolution(const FieldConfig& config, int level) {
  if (config.n_levels == 1) return static_cast<std::uint32_t>(config.base_resolution);
  const double n_min = config.base_resolution;
  const double growth = std::exp((std::log(config.finest_resolution()) - std::log(n_min)) /
                                 static_cast<double>(config.n_levels - 1));
  // The small epsilon keeps floor(16 * b^15) == 2048 when rounding lands just below.
  return static_cast<std::uint32_t>(std::floor(n_min * std::pow(growth, level) + 1e-6));
}

ParamLayout ParamLayout::build(const FieldConfig& config) {
  config.check();
  ParamLayout layout;
  const std::uint64_t table = config.hashmap_size();
  std::int64_t offset = 0;
  for (int l = 0; l < config.n_levels; ++l) {
    GridLevel level;
    level.resolution = level_resolution(config, l);
    const std::uint64_t side = std::uint64_t{level.resolution} + 1;
    const std::uint64_t dense_entries = side * side * side;
    level.dense = dense_entries <= table;
    level.hash_add_x = !level.dense && config.hash == GridHash::AddX;
    level.n_entries = static_cast<std::uint32_t>(std::min(dense_entries, table));
    level.offset = offset;
    offset += std::int64_t{level.n_entries} * config.n_features_per_level;
    layout.levels.push_back(level);
  }
  layout.n_grid_params = offset;

  auto add_mlp = [&](std::vector<MatrixLayout>& layers, int in, int width, int hidden, int out) {
    int fan_in = in;
    for (int k = 0; k <= hidden; ++k) {
      MatrixLayout m;
      m.cols = fan_in;
      m.rows = k == hidden ? out : width;
      m.offset = offset;
      offset += m.size();
      layers.push_back(m);
      fan_in = m.rows;
      layout.max_width = std::max({layout.max_width, m.rows, m.cols});
    }
  };
  add_mlp(layout.density_layers, config.encoding_dims(), config.density_hidden_width,
          config.density_hidden_layers, config.geo_feature_dims);
  add_mlp(layout.color_layers, config.color_input_dims(), config.color_hidden_width,
          config.color_hidden_layers, 3);
  layout.n_mlp_params = offset - layout.n_grid_params;
  return layout;
}

}  // namespace adf::field
