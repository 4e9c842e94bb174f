#include "missing_images.h"

#include "adf/core/error.h"

namespace adf::detail {

void apply_missing_images_policy(const std::vector<MissingImage>& missing, MissingImages policy,
                                 std::vector<View>& views, std::vector<std::string>& skipped) {
  if (missing.empty() || policy == MissingImages::Ignore) return;
  const MissingImage& first = missing.front();
  const std::string count = std::to_string(missing.size()) + " of " + std::to_string(views.size());
  if (policy == MissingImages::Error) {
    throw_input_error(first.file, first.field,
                      "image '" + first.name + "' not found (looked for " + first.looked_for.string() +
                          "); " + count +
                          " views lack their image (--skip-missing-images drops them)");
  }
  if (missing.size() == views.size()) {
    throw_input_error(first.file, "", "no view has its image (" + count + " missing, the first is " +
                                          first.looked_for.string() + ")");
  }
  std::vector<bool> drop(views.size(), false);
  for (const MissingImage& m : missing) drop[m.view_index] = true;
  std::vector<View> kept;
  kept.reserve(views.size() - missing.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (drop[i])
      skipped.push_back(views[i].name);
    else
      kept.push_back(std::move(views[i]));
  }
  views = std::move(kept);
}

}  // namespace adf::detail
