#pragma once
// Private: the policy for views whose image file is missing (scene.h, MissingImages).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "adf/core/scene.h"

namespace adf::detail {

struct MissingImage {
  std::size_t view_index = 0;       // into the reader's list of views
  std::string file;                 // the scene file that names the image
  std::string field;                // e.g. "frames[4].file_path" or "image 5"
  std::string name;                 // the image name as the file spells it
  std::filesystem::path looked_for; // the path tried on disk
};

// With MissingImages::Error and a non-empty `missing`, throws an InputError naming the first
// missing image and how many of `num_views` lack theirs. With Skip, removes those views from
// `views` and appends their names to `skipped`; throws when no view is left.
void apply_missing_images_policy(const std::vector<MissingImage>& missing, MissingImages policy,
                                 std::vector<View>& views, std::vector<std::string>& skipped);

}  // namespace adf::detail
