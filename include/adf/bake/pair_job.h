#pragma once
// What bake_pair needs of one pair besides the renderer, and the cache of foreground textures
// that adf bake and adf_bake_bench draw them from.
//
// Pair k's foreground draws come from the stream (seed, k + 2^32) (not a pose sampler stream):
// first the training view whose photo, or half-resolution render, is the texture source (only
// when the pair has foreground; texture_source.h), then bake_pair's draws. Each (view, size) is
// read or rendered once per run: many pairs draw the same view.
#include <cstdint>
#include <filesystem>
#include <map>
#include <tuple>
#include <vector>

#include "adf/bake/bake_pair.h"
#include "adf/bake/pair_renderer.h"
#include "adf/bake/pose_pairs.h"
#include "adf/core/camera.h"
#include "adf/core/image.h"
#include "adf/core/random.h"

namespace adf::bake {

struct PairJob {
  int index = 0;
  Camera camera;                    // the bake camera of both frames
  PosePair pair;
  Pcg32 rng;                        // the pair's foreground stream, after the texture draw
  const Image8* texture = nullptr;  // the foreground texture source; null without foreground
  int texture_view = -1;            // the training view it shows; -1 without foreground
  double baseline = 0.0;            // stereo samples (stereo_pairs.h): b, input units; 0 for flow pairs
};

class PairJobs {
 public:
  // The renderer must outlive this object. photos: one per model view (texture_source.h's
  // find_training_photos), the texture sources; empty: the renderer renders them.
  PairJobs(const PairRenderer& renderer, std::uint64_t seed, int num_foreground,
           std::vector<std::filesystem::path> photos = {});
  PairJobs(const PairJobs&) = delete;
  PairJobs& operator=(const PairJobs&) = delete;

  // Pair `index`'s job, reading or rendering its texture source on first use. Not thread-safe;
  // the texture stays valid as long as this object.
  PairJob make(int index, const Camera& camera, const PosePair& pair);

  bool uses_photos() const { return !photos_.empty(); }
  int texture_views() const { return views_; }        // views read or rendered
  double texture_seconds() const { return seconds_; }  // wall time of those reads or renders

 private:
  const PairRenderer* renderer_;
  std::uint64_t seed_;
  int num_foreground_;
  std::vector<std::filesystem::path> photos_;
  std::map<std::tuple<int, int, int>, Image8> textures_;  // (view, width, height)
  int views_ = 0;
  double seconds_ = 0.0;
};

// bake_pair on a job (its rng advances).
BakedPair bake_pair(const PairRenderer& renderer, PairJob& job, const BakePairOptions& options,
                    BakeStageTimes* times = nullptr);

}  // namespace adf::bake
