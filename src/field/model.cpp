#include "adf/field/model.h"

#include <vector>

#include "adf/field/contraction.h"

namespace adf::field {

Model::Model(const FieldConfig& config, const OccupancyGridOptions& occupancy_options)
    : field(config), occupancy(occupancy_options) {}

void Model::density_work(const float* positions_work, int n, float* sigma_out) const {
  thread_local std::vector<Eigen::Vector3f> grid_coords;
  grid_coords.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f x(positions_work[3 * i], positions_work[3 * i + 1], positions_work[3 * i + 2]);
    grid_coords[static_cast<size_t>(i)] = grid_coord_from_work(x);
  }
  field.forward_density(grid_coords, std::span<float>(sigma_out, static_cast<size_t>(n)));
}

DensityFn Model::density_fn() const {
  return [this](const float* p, int n, float* s) { density_work(p, n, s); };
}

}  // namespace adf::field
