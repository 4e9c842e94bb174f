#pragma once
// Camera rays in the field's working frame (x_work = work_from_world * x_world).
#include <Eigen/Core>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/pose.h"
#include "adf/core/random.h"
#include "adf/core/scene.h"

namespace adf {

struct Ray {
  Eigen::Vector3f origin;  // working frame
  Eigen::Vector3f dir;     // working frame, unit length
  // depth_z (input world units) of the point at distance t_ray along this ray:
  // depth_z = t_ray * depth_z_per_t.
  float depth_z_per_t = 1.0f;
};

// Turns (camera, cam_from_world) into rays in the working frame for any continuous pixel.
class RayGenerator {
 public:
  RayGenerator(const Camera& camera, const Rigid3d& cam_from_world, const Sim3d& work_from_world);
  Ray ray(double px, double py) const;  // pixel coordinates; the centre of (u, v) is (u+.5, v+.5)
  Ray pixel_center_ray(int u, int v) const { return ray(u + 0.5, v + 0.5); }
  const Camera& camera() const { return camera_; }

 private:
  Camera camera_;
  Eigen::Matrix3d work_from_cam_rotation_;
  Eigen::Vector3d origin_work_;
  double work_scale_;
};

// The training pixels of a scene: uniform random (view, jittered pixel) draws with their colours.
class TrainingPixels {
 public:
  // `view_indices` selects the training views of scene (whose images must be loaded).
  TrainingPixels(const Scene& scene, std::vector<int> view_indices);
  // Draws one pixel uniformly over all training pixels, jittered inside the pixel. rgb is the
  // pixel as loaded (RGBA composited over scene.background); alpha is its alpha, 1 for opaque
  // images.
  void sample(Pcg32& rng, Ray& ray, Eigen::Vector3f& rgb) const;
  void sample(Pcg32& rng, Ray& ray, Eigen::Vector3f& rgb, float& alpha) const;
  // Draws one observation of a sparse point (Scene::points seen by a training view, per
  // Scene::point_views) uniformly: the ray through the point's projection, the pixel's colour,
  // and t_point, the distance along the ray (working frame) at which the point lies. Only when
  // num_point_observations() > 0.
  void sample_point(Pcg32& rng, Ray& ray, Eigen::Vector3f& rgb, float& t_point) const;
  std::int64_t num_point_observations() const { return static_cast<std::int64_t>(observations_.size()); }
  // Whether any training view has an alpha channel.
  bool has_alpha() const { return has_alpha_; }
  std::int64_t num_pixels() const { return total_pixels_; }
  const std::vector<int>& view_indices() const { return view_indices_; }

 private:
  const Scene* scene_;
  std::vector<int> view_indices_;
  std::vector<RayGenerator> generators_;
  std::vector<std::int64_t> first_pixel_;  // prefix sums of pixel counts, one per view + 1
  struct PointObservation {
    int k = 0;                 // into view_indices_
    float px = 0, py = 0;      // the point's projection (continuous pixel coordinates)
    float t_point = 0;         // distance along the ray to the point (working frame)
  };
  std::vector<PointObservation> observations_;
  std::int64_t total_pixels_ = 0;
  bool has_alpha_ = false;
};

}  // namespace adf
