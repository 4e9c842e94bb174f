#pragma once
// Where the foreground pieces' textures come from (the paper: crops of other photos of the scene).
//
// Pair k draws a training view v (pair_job.h); its texture source is that view's photo, read from
// the scene the model was trained on (Model::scene_source) and resampled to half the bake's
// output size, or, when the photos are not at hand (a model baked away from its scene), the
// model's half-resolution render of view v (PairRenderer::render_texture, ~0.2 s a view at
// 320x240: ~10% of a bake's time). The manifest records which was used.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "adf/core/image.h"
#include "adf/field/model.h"

namespace adf::bake {

enum class TextureChoice {
  Auto,     // photos when every training view's photo is found, else renders
  Photos,   // photos; an InputError when they are not found
  Renders,  // renders of the training views
};
// The --textures values of adf bake and adf_bake_bench: "auto", "photos", "renders".
const std::map<std::string, TextureChoice>& texture_choices();

// The photo of every view of `model` (by view index), from model.scene_source: the scene is
// loaded without decoding images and its views matched to the model's by name. nullopt, with
// the reason in `why`, when the source is unset or unreadable, a view is missing from it, or a
// photo file does not exist.
std::optional<std::vector<std::filesystem::path>> find_training_photos(const field::Model& model,
                                                                       std::string& why);

// The texture sources `choice` gives: the training photos (one per model view) or, empty, renders.
// Under Auto, `why` says why the photos were not used (empty when they were); under Photos their
// absence is an InputError naming `source` (the model folder).
std::vector<std::filesystem::path> texture_photos(const field::Model& model, TextureChoice choice,
                                                  const std::string& source, std::string& why);

// The photo resampled to width x height: an integer box downscale by the largest factor that
// keeps it at least that size, then bilinear sampling at the output pixel centres. InputError
// naming the file when it cannot be read.
Image8 photo_texture(const std::filesystem::path& photo, int width, int height);

// Resamples an image as photo_texture does (exposed for tests).
Image8 resample_image(const Image8& image, int width, int height);

}  // namespace adf::bake
