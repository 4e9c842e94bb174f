#include "adf/bake/pair_job.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "adf/bake/texture_source.h"
#include "adf/core/error.h"

namespace adf::bake {

PairJobs::PairJobs(const PairRenderer& renderer, std::uint64_t seed, int num_foreground,
                   std::vector<std::filesystem::path> photos)
    : renderer_(&renderer), seed_(seed), num_foreground_(num_foreground), photos_(std::move(photos)) {
  ADF_CHECK(photos_.empty() || photos_.size() == renderer.model().model().views.size(),
            "one photo a model view");
}

PairJob PairJobs::make(int index, const Camera& camera, const PosePair& pair) {
  PairJob job;
  job.index = index;
  job.camera = camera;
  job.pair = pair;
  job.rng = Pcg32(seed_, static_cast<std::uint64_t>(index) + (std::uint64_t{1} << 32));
  if (num_foreground_ <= 0) return job;
  const field::Model& model = renderer_->model().model();
  const int v = static_cast<int>(job.rng.next_below(static_cast<std::uint32_t>(model.views.size())));
  const Camera tex_cam = bake_camera(model.cameras[model.views[v].camera_index], std::max(1, camera.width / 2),
                                     std::max(1, camera.height / 2));
  const auto key = std::make_tuple(v, tex_cam.width, tex_cam.height);
  auto it = textures_.find(key);
  if (it == textures_.end()) {
    const auto start = std::chrono::steady_clock::now();
    Image8 texture = photos_.empty()
                         ? renderer_->render_texture(tex_cam, model.views[v].cam_from_world)
                         : photo_texture(photos_[static_cast<size_t>(v)], tex_cam.width, tex_cam.height);
    it = textures_.emplace(key, std::move(texture)).first;
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++views_;
  }
  job.texture = &it->second;
  job.texture_view = v;
  return job;
}

BakedPair bake_pair(const PairRenderer& renderer, PairJob& job, const BakePairOptions& options, BakeStageTimes* times) {
  static const Image8 kNoTexture;
  return bake_pair(renderer, job.camera, job.pair, job.texture ? *job.texture : kNoTexture, job.rng, options, times);
}

}  // namespace adf::bake
