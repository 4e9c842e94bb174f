#include "adf/core/rays.h"

#include <algorithm>

#include "adf/core/error.h"

namespace adf {

RayGenerator::RayGenerator(const Camera& camera, const Rigid3d& cam_from_world, const Sim3d& work_from_world)
    : camera_(camera) {
  const Rigid3d world_from_cam = cam_from_world.inverse();
  work_from_cam_rotation_ = work_from_world.rotation * world_from_cam.rotation;
  origin_work_ = work_from_world * world_from_cam.translation;
  work_scale_ = work_from_world.scale;
}

Ray RayGenerator::ray(double px, double py) const {
  const Eigen::Vector3d dir_cam = camera_.unproject({px, py});  // z = 1
  const double norm = dir_cam.norm();
  Ray r;
  r.origin = origin_work_.cast<float>();
  r.dir = (work_from_cam_rotation_ * (dir_cam / norm)).cast<float>();
  // A unit step along the ray is 1/scale world units, of which the z component is 1/norm.
  r.depth_z_per_t = static_cast<float>(1.0 / (norm * work_scale_));
  return r;
}

TrainingPixels::TrainingPixels(const Scene& scene, std::vector<int> view_indices)
    : scene_(&scene), view_indices_(std::move(view_indices)) {
  ADF_CHECK(scene.images.size() == scene.views.size(), "training needs the scene's images loaded");
  ADF_CHECK(!view_indices_.empty(), "no training views");
  first_pixel_.push_back(0);
  for (int v : view_indices_) {
    const Camera& cam = scene.camera_of(v);
    generators_.emplace_back(cam, scene.views[v].cam_from_world, scene.work_from_world);
    const Image8& img = scene.images[v];
    ADF_CHECK(img.width == cam.width && img.height == cam.height, "image size != camera size");
    total_pixels_ += static_cast<std::int64_t>(img.width) * img.height;
    if (static_cast<size_t>(v) < scene.alpha.size() && !scene.alpha[static_cast<size_t>(v)].empty()) {
      ADF_CHECK(scene.alpha[static_cast<size_t>(v)].size() == static_cast<size_t>(img.width) * img.height,
                "alpha size != image size");
      has_alpha_ = true;
    }
    first_pixel_.push_back(total_pixels_);
  }
  if (scene.point_views.size() != scene.points.size()) return;
  std::vector<int> k_of_view(scene.views.size(), -1);
  for (size_t k = 0; k < view_indices_.size(); ++k) k_of_view[static_cast<size_t>(view_indices_[k])] = static_cast<int>(k);
  for (size_t p = 0; p < scene.points.size(); ++p) {
    const Eigen::Vector3d x_work = scene.work_from_world * scene.points[p];
    for (const int v : scene.point_views[p]) {
      const int k = v >= 0 && v < static_cast<int>(k_of_view.size()) ? k_of_view[static_cast<size_t>(v)] : -1;
      if (k < 0) continue;  // a held-out view
      const Eigen::Vector3d x_cam = scene.views[static_cast<size_t>(v)].cam_from_world * scene.points[p];
      if (!(x_cam.z() > 0.0)) continue;
      const Camera& cam = generators_[static_cast<size_t>(k)].camera();
      const Eigen::Vector2d px = cam.project(x_cam);
      if (!(px.x() >= 0.0 && px.y() >= 0.0 && px.x() < cam.width && px.y() < cam.height)) continue;
      const Ray ray = generators_[static_cast<size_t>(k)].ray(px.x(), px.y());
      const float t = static_cast<float>((x_work - ray.origin.cast<double>()).dot(ray.dir.cast<double>()));
      if (!(t > 0.0f)) continue;
      observations_.push_back({k, static_cast<float>(px.x()), static_cast<float>(px.y()), t});
    }
  }
}

void TrainingPixels::sample_point(Pcg32& rng, Ray& ray, Eigen::Vector3f& rgb, float& t_point) const {
  ADF_CHECK(!observations_.empty(), "no sparse point observations");
  const PointObservation& o = observations_[rng.next_u32() % observations_.size()];
  const Image8& img = scene_->images[view_indices_[static_cast<size_t>(o.k)]];
  ray = generators_[static_cast<size_t>(o.k)].ray(o.px, o.py);
  rgb = img.color(std::min(static_cast<int>(o.px), img.width - 1), std::min(static_cast<int>(o.py), img.height - 1));
  t_point = o.t_point;
}

void TrainingPixels::sample(Pcg32& rng, Ray& ray, Eigen::Vector3f& rgb) const {
  float alpha = 1.0f;
  sample(rng, ray, rgb, alpha);
}

void TrainingPixels::sample(Pcg32& rng, Ray& ray, Eigen::Vector3f& rgb, float& alpha) const {
  const std::uint64_t r = (static_cast<std::uint64_t>(rng.next_u32()) << 32) | rng.next_u32();
  const std::int64_t pixel = static_cast<std::int64_t>(r % static_cast<std::uint64_t>(total_pixels_));
  const auto it = std::upper_bound(first_pixel_.begin(), first_pixel_.end(), pixel);
  const size_t k = static_cast<size_t>(it - first_pixel_.begin()) - 1;
  const Image8& img = scene_->images[view_indices_[k]];
  const std::int64_t local = pixel - first_pixel_[k];
  const int u = static_cast<int>(local % img.width);
  const int v = static_cast<int>(local / img.width);
  ray = generators_[k].ray(u + rng.next_double(), v + rng.next_double());
  rgb = img.color(u, v);
  const size_t view = static_cast<size_t>(view_indices_[k]);
  alpha = view < scene_->alpha.size() && !scene_->alpha[view].empty()
              ? scene_->alpha[view][static_cast<size_t>(local)] / 255.0f
              : 1.0f;
}

}  // namespace adf
