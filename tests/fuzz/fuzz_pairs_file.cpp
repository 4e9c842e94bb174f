// The pairs file of `adf bake --pairs-file` (bake/pose_pairs.h), read against a model with
// four training views.
#include "adf/bake/pose_pairs.h"
#include "adf/field/model.h"
#include "fuzz_support.h"

namespace {

const adf::field::Model& four_view_model() {
  static const adf::field::Model model = [] {
    adf::field::FieldConfig config;  // the smallest field: the reader only looks at the views
    config.n_levels = 1;
    config.log2_hashmap_size = 4;
    adf::field::Model m(config);
    for (int v = 0; v < 4; ++v) {
      adf::field::ModelView view;
      view.name = "view_" + std::to_string(v);
      view.cam_from_world.translation.x() = 0.1 * v;
      m.views.push_back(view);
    }
    return m;
  }();
  return model;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = adf::fuzz::fresh_scratch_dir() / "pairs.json";
  adf::fuzz::write_file(path, data, size);
  adf::fuzz::expect_input_error_at_most([&] { (void)adf::bake::read_pairs_file(path, four_view_model()); });
  return 0;
}
