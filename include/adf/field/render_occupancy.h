#pragma once
// The occupancy grid the renderers march at inference (adf render, adf bake): the trained grid
// (occupancy_grid.h) refined `factor` times inside the identity box [-1,1]^3, from the field's
// own density on the finer lattice. RenderModel (render_model.h) builds it from the frozen
// field, the density the renderers evaluate.
//
// Why: a trained cell is occupied when a surface passes anywhere through it, so a ray entering
// it marches every step up to the surface: on the 5-minute synth model ~9 of a ray's ~22
// evaluated samples lie in front of the surface with transmittance still > 0.99. Cells half as
// wide cut those to ~5 (on that model: 18.4 samples per ray against 22.0 with the trained grid,
// held-out PSNR 0.01-0.04 dB lower, median midpoint depth 0.0003% apart).
//
// A fine cell inside the box is occupied when its parent cell is, and the optical thickness
// tau = sigma * spacing.reference_step of one march step (the trained grid's quantity) at one of
// its 8 corners or its centre exceeds the trained grid's threshold. Not dilated: a cell of solid
// matter has a corner inside it, and one neighbour of margin gave back every sample it saved.
// A surface is therefore never lost, only matter thinner than a fine cell whose density peaks
// between the 9 points (the trained grid samples one point per cell and update, so it has the
// same blind spot at twice the scale). Beyond the box (contracted cells, |x|^2-stretched) every
// fine cell keeps its parent's state.
//
// Deterministic (fixed lattice points, no randomness); a grid that was never updated (all
// occupied) is returned as it is.
#include <string>

#include "adf/field/occupancy_grid.h"

namespace adf::field {

// Throws adf::InputError naming `source` and the field occupancy_refine unless factor is 1, 2 or 4.
void check_occupancy_refine(int factor, const std::string& source);

// The refined grid (resolution factor * grid.resolution(), at most 1024). factor in {1, 2, 4};
// density_work as OccupancyGrid::update's (thread-safe, working-frame positions).
OccupancyGrid refine_occupancy_grid(const OccupancyGrid& grid, const DensityFn& density_work, int factor = 2);

}  // namespace adf::field
