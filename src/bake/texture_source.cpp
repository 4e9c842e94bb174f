#include "adf/bake/texture_source.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "adf/core/error.h"
#include "adf/core/scene.h"

namespace adf::bake {

namespace fs = std::filesystem;

const std::map<std::string, TextureChoice>& texture_choices() {
  static const std::map<std::string, TextureChoice> choices = {
      {"auto", TextureChoice::Auto}, {"photos", TextureChoice::Photos}, {"renders", TextureChoice::Renders}};
  return choices;
}

std::optional<std::vector<fs::path>> find_training_photos(const field::Model& model, std::string& why) {
  if (model.scene_source.empty()) {
    why = "the model records no scene";
    return std::nullopt;
  }
  Scene scene;
  try {
    SceneLoadOptions options;
    options.load_images = false;
    options.missing_images = MissingImages::Ignore;
    scene = load_scene(model.scene_source, options);
  } catch (const InputError& e) {
    why = std::string("its scene cannot be read: ") + e.what();
    return std::nullopt;
  }
  std::map<std::string, const View*> by_name;
  for (const View& v : scene.views) by_name.emplace(v.name, &v);
  std::vector<fs::path> photos;
  photos.reserve(model.views.size());
  for (const field::ModelView& mv : model.views) {
    const auto it = by_name.find(mv.name);
    if (it == by_name.end()) {
      why = "view " + mv.name + " is not in " + model.scene_source;
      return std::nullopt;
    }
    std::error_code ec;
    if (!fs::is_regular_file(it->second->image_path, ec)) {
      why = "photo " + it->second->image_path.string() + " does not exist";
      return std::nullopt;
    }
    photos.push_back(it->second->image_path);
  }
  if (photos.empty()) {
    why = "the model has no views";
    return std::nullopt;
  }
  return photos;
}

std::vector<fs::path> texture_photos(const field::Model& model, TextureChoice choice, const std::string& source,
                                     std::string& why) {
  why.clear();
  if (choice == TextureChoice::Renders) return {};
  if (auto found = find_training_photos(model, why)) return std::move(*found);
  if (choice == TextureChoice::Photos)
    throw_input_error(source, "scene_source", "--textures photos: the training photos are not found (" + why + ")");
  return {};
}

Image8 resample_image(const Image8& image, int width, int height) {
  ADF_CHECK(image.width > 0 && image.height > 0 && width > 0 && height > 0, "resampling an empty image");
  const int factor = std::max(1, std::min(image.width / width, image.height / height));
  const Image8 box = factor > 1 ? downscale_box(image, factor) : image;
  if (box.width == width && box.height == height) return box;
  Image8 out(width, height);
  const double sx = static_cast<double>(box.width) / width, sy = static_cast<double>(box.height) / height;
  for (int y = 0; y < height; ++y) {
    // Output pixel centre in source pixel coordinates (centres at +0.5), clamped to the centres.
    const double fy = std::clamp((y + 0.5) * sy - 0.5, 0.0, box.height - 1.0);
    const int y0 = static_cast<int>(fy), y1 = std::min(y0 + 1, box.height - 1);
    const double ay = fy - y0;
    for (int x = 0; x < width; ++x) {
      const double fx = std::clamp((x + 0.5) * sx - 0.5, 0.0, box.width - 1.0);
      const int x0 = static_cast<int>(fx), x1 = std::min(x0 + 1, box.width - 1);
      const double ax = fx - x0;
      for (int c = 0; c < 3; ++c) {
        const double top = (1.0 - ax) * box.pixel(x0, y0)[c] + ax * box.pixel(x1, y0)[c];
        const double bottom = (1.0 - ax) * box.pixel(x0, y1)[c] + ax * box.pixel(x1, y1)[c];
        out.pixel(x, y)[c] = static_cast<std::uint8_t>(std::lround((1.0 - ay) * top + ay * bottom));
      }
    }
  }
  return out;
}

Image8 photo_texture(const fs::path& photo, int width, int height) {
  return resample_image(read_image_rgb8(photo), width, height);
}

}  // namespace adf::bake
