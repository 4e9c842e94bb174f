// Baking with the hybrid renderer (mesh-guided frames and AO_occ) against the field path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "adf/bake/dataset_writer.h"
#include "adf/bake/flow_io.h"
#include "adf/bake/pair_renderer.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "bake_test_model.h"
#include "support/test_support.h"

namespace adf::bake {
namespace {

BakeOptions options(RendererChoice renderer) {
  BakeOptions o;
  o.pairs = 2;
  o.seed = 9;
  o.bake.num_foreground = 0;  // the comparison is about the scene's own labels
  o.renderer = renderer;
  return o;
}

TEST(HybridBake, LabelsAgreeWithTheFieldPath) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const field::Model& model = test::tiny_bake_model();
  const auto field_dir = test::temp_dir("bake_field"), hybrid_dir = test::temp_dir("bake_hybrid");
  const BakeSummary sf = bake_dataset(model, "tiny-model", field_dir, options(RendererChoice::Field), {},
                                      &test::tiny_bake_mesh());
  const BakeSummary sh = bake_dataset(model, "tiny-model", hybrid_dir, options(RendererChoice::Auto), {},
                                      &test::tiny_bake_mesh());
  EXPECT_EQ(sf.renderer, RendererChoice::Field);
  EXPECT_EQ(sh.renderer, RendererChoice::Hybrid);
  const nlohmann::json mf = nlohmann::json::parse(read_text_file(field_dir / "manifest.json"));
  const nlohmann::json mh = nlohmann::json::parse(read_text_file(hybrid_dir / "manifest.json"));
  EXPECT_EQ(mf["renderer"], "field");
  EXPECT_EQ(mh["renderer"], "hybrid");
  ASSERT_EQ(mh["pairs"].size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const nlohmann::json& ef = mf["pairs"][k];
    const nlohmann::json& eh = mh["pairs"][k];
    EXPECT_EQ(eh["renderer"], "hybrid");
    EXPECT_EQ(ef["cam_from_world_j"], eh["cam_from_world_j"]);  // the same pose pairs
    // 0.05: the hybrid path resamples each ray from t_hit - band (another sample lattice), which
    // moves midpoint depths by a fraction of a step and flips pixels that sit at a threshold.
    EXPECT_NEAR(eh["statistics"]["valid_fraction"].get<double>(), ef["statistics"]["valid_fraction"].get<double>(),
                0.05);
    // The unfiltered flows (the tiny model keeps few labels): pixels with a flow on both paths.
    const FlowField ff = read_flow_flo(field_dir / ef["files"]["flow_flo"].get<std::string>());
    const FlowField fh = read_flow_flo(hybrid_dir / eh["files"]["flow_flo"].get<std::string>());
    std::vector<double> errors;
    size_t both = 0, either = 0;
    for (int y = 0; y < ff.height; ++y)
      for (int x = 0; x < ff.width; ++x) {
        either += ff.is_valid(x, y) || fh.is_valid(x, y);
        if (!(ff.is_valid(x, y) && fh.is_valid(x, y))) continue;
        ++both;
        errors.push_back(std::hypot(ff.u(x, y) - fh.u(x, y), ff.v(x, y) - fh.v(x, y)));
      }
    ASSERT_GT(both, 0u) << "pair " << k << " has no pixel with a flow on both paths";
    // 0.8: the hybrid path finds a surface where the field path does (its misses fall back).
    EXPECT_GE(static_cast<double>(both), 0.8 * static_cast<double>(either));
    std::sort(errors.begin(), errors.end());
    // 0.1 px median, 0.5 px at the 95th percentile: a few-percent depth change from resampling
    // moves the flow of this small (32x24) view by well under a pixel.
    EXPECT_LT(errors[errors.size() / 2], 0.1) << "pair " << k;
    EXPECT_LT(errors[errors.size() * 95 / 100], 0.5) << "pair " << k;
  }
}

TEST(HybridBake, RendererChoice) {
  const field::RenderModel& model = test::tiny_bake_render_model();
  EXPECT_EQ(make_pair_renderer(model, nullptr, RendererChoice::Auto, "m").kind(), RendererChoice::Field);
  EXPECT_EQ(make_pair_renderer(model, &test::tiny_bake_mesh(), RendererChoice::Auto, "m").kind(),
            RendererChoice::Hybrid);
  EXPECT_EQ(make_pair_renderer(model, &test::tiny_bake_mesh(), RendererChoice::Field, "m").kind(),
            RendererChoice::Field);
  EXPECT_THROW(make_pair_renderer(model, nullptr, RendererChoice::Hybrid, "m"), InputError);
  EXPECT_EQ(parse_renderer("hybrid", "cli"), RendererChoice::Hybrid);
  EXPECT_THROW(parse_renderer("embree", "cli"), InputError);
}

}  // namespace
}  // namespace adf::bake
