#pragma once
// The options of the commands that render (adf render, adf bake, adf validate, adf run, adf
// batch), each defined once as an OptionSchema entry over whichever struct holds its value.
#include <map>
#include <string>

#include "adf/bake/mask_table.h"
#include "adf/bake/pair_renderer.h"
#include "option_schema.h"

namespace adf::cli {

inline const std::map<std::string, bake::RendererChoice>& renderer_choices() {
  static const std::map<std::string, bake::RendererChoice> choices = {
      {"auto", bake::RendererChoice::Auto}, {"field", bake::RendererChoice::Field}, {"hybrid", bake::RendererChoice::Hybrid}};
  return choices;
}

// --renderer field | hybrid | auto.
template <class Options, class Field>
void add_renderer_option(OptionSchema<Options>& s, Field field) {
  s.choice("--renderer", field, renderer_choices(),
           "field | hybrid (mesh-guided, needs MODEL/mesh.ply) | auto (hybrid when the mesh exists; default)");
}

// --occupancy-refine: the occupancy grid the renderers march (field/render_model.h).
template <class Options, class Field>
void add_occupancy_refine_option(OptionSchema<Options>& s, Field field) {
  s.value("--occupancy-refine", field, "Occupancy grid refinement for rendering: 2 (default) or 4; 1 marches the trained grid",
          [](CLI::Option* o) { o->check(CLI::IsMember({1, 2, 4})); });
}

// --fp32-mlp: the MLPs in fp32 instead of bf16 (field/render_model.h).
template <class Options, class Field>
void add_fp32_mlp_option(OptionSchema<Options>& s, Field field) {
  s.flag("--fp32-mlp", field,
         "Run the MLPs in fp32 (default: bf16 where the CPU has AVX512-BF16; docs/benchmarks.md has the difference)");
}

// Each mask's threshold (bake::kMasks: --th-occ, --th-ssim, ...).
inline OptionSchema<bake::MaskThresholds> mask_threshold_option_schema() {
  OptionSchema<bake::MaskThresholds> s;
  for (int k = 0; k < bake::kNumMasks; ++k)  // CLI11 shows each default (=0.3)
    s.value(std::string(bake::kMasks[k].flag), [k](auto& th) -> auto& { return th.value[k]; },
            std::string(bake::kMasks[k].help));
  return s;
}

// --renderer, --occupancy-refine, --fp32-mlp and the thresholds of a struct that names them as
// bake::BakeOptions and validate::ValidationOptions do.
template <class Options>
void add_bake_render_options(OptionSchema<Options>& s) {
  add_renderer_option(s, ADF_FIELD(renderer));
  add_occupancy_refine_option(s, ADF_FIELD(occupancy_refine));
  add_fp32_mlp_option(s, ADF_FIELD(fp32_mlp));
  s.include(mask_threshold_option_schema(), ADF_FIELD(bake.thresholds));
}

}  // namespace adf::cli
