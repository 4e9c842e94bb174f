#pragma once
// Writing a baked dataset (docs/format.md): per pair the images, flows, masks, depths, tau, a
// visualisation and a per-pair manifest entry manifest/<id>.json, written last, so a pair is
// complete exactly when its entry exists and lists files that all exist. A re-run skips complete
// pairs and recomputes the others; manifest.json is rebuilt from the entries at the end.
// Every file is written atomically; the same options give byte-identical files.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "adf/bake/bake_pair.h"
#include "adf/bake/pair_renderer.h"
#include "adf/bake/pose_pairs.h"
#include "adf/bake/stereo_pairs.h"
#include "adf/bake/texture_source.h"
#include "adf/field/model.h"
#include "adf/geometry/triangle_mesh.h"

namespace adf::bake {

inline constexpr const char* kDatasetFormatName = "adf-flow-dataset";
// 2: masks gain M_mb, thresholds "mb". 3: one file a mask (masks/<id>_<name>.exr) and every
// single-channel EXR's channel named kDatasetExrChannel, so OpenCV reads them (docs/format.md).
inline constexpr int kDatasetFormatVersion = 3;
// OpenCV's EXR reader knows only R, G, B, A and Y: any other channel reads back as zeros.
inline constexpr const char* kDatasetExrChannel = "Y";

struct BakeOptions {
  int pairs = 20;                       // sampled pairs (ignored with pairs_file)
  std::uint64_t seed = 0;
  int width = 0, height = 0;            // 0: the model's training resolution
  std::filesystem::path pairs_file;     // explicit pairs instead of sampling
  PosePairOptions poses;
  BakePairOptions bake;
  RendererChoice renderer = RendererChoice::Auto;  // auto: hybrid when a mesh is given
  HybridBakeOptions hybrid;
  // The field::RenderModel the renderers read (field/render_model.h): the model's occupancy
  // grid refined this many times inside the unit box: 2 (default) or 4; 1 marches the trained
  // grid as it is.
  int occupancy_refine = 2;
  // Its MLP layers in fp32 instead of bf16 (the manifest records which ran).
  bool fp32_mlp = false;
  // Pairs baked at once (pair_pipeline.h): one pair's single-threaded stages and its file writes
  // overlap the others' rendering. The dataset does not depend on it.
  int pairs_in_flight = 3;
  // The foreground pieces' texture sources (texture_source.h): the training photos when found
  // (auto), or always the photos, or always renders of the training views.
  TextureChoice textures = TextureChoice::Auto;
  // Stereo samples (stereo_pairs.h, stereo_sample.h; the layout of docs/format.md "Stereo
  // datasets") instead of flow pairs; not with pairs_file. Their foreground is off.
  StereoOptions stereo;
  void check() const;
};

struct BakeProgress {
  int done = 0, total = 0, skipped = 0;
  double elapsed_seconds = 0.0;
};

struct BakeSummary {
  int pairs = 0, baked = 0, skipped = 0;
  double mean_valid_fraction = 0.0;
  RendererChoice renderer = RendererChoice::Field;  // the one used (field or hybrid)
  bool photo_textures = false;                      // the foreground textures were photos
  std::string textures_note;                        // why renders were used under auto (else empty)
};

// "000042"
std::string pair_id(int index);

// model_dir is recorded in the manifest (and model.scene_source as the scene). mesh_world: the
// model's mesh in the input world frame (MODEL/mesh.ply) or null; options.renderer picks the
// renderer from it (make_pair_renderer) and the manifest records the one used. trained: as
// trained; bake_dataset turns it into the field::RenderModel the renderers read (its grid
// refined by options.occupancy_refine, its MLPs as options.fp32_mlp says): move it in when it
// is not needed afterwards, and nothing is copied.
BakeSummary bake_dataset(field::Model trained, const std::filesystem::path& model_dir,
                         const std::filesystem::path& out_dir, const BakeOptions& options,
                         const std::function<void(const BakeProgress&)>& progress = {},
                         const TriangleMesh* mesh_world = nullptr);

}  // namespace adf::bake
