#pragma once
// A tiny analytic scene for field tests: a textured sphere at the world origin seen by a ring of
// pinhole cameras, in front of a smooth environment at infinity. Rendered exactly by ray-sphere
// intersection (no Embree), so the field stage's tests need nothing above it.
#include <cmath>

#include "adf/core/normalization.h"
#include "adf/core/scene.h"

namespace adf::test {

inline Eigen::Vector3f sphere_albedo(const Eigen::Vector3d& p) {
  const double a = 0.5 + 0.4 * std::sin(9.0 * p.x() + 2.0 * p.y());
  const double b = 0.5 + 0.4 * std::sin(7.0 * p.y() - 3.0 * p.z() + 1.0);
  const double c = 0.5 + 0.4 * std::sin(8.0 * p.z() + 5.0 * p.x() + 2.0);
  return {static_cast<float>(a), static_cast<float>(b), static_cast<float>(c)};
}

inline Eigen::Vector3f environment(const Eigen::Vector3d& d) {
  return {static_cast<float>(0.3 + 0.2 * d.x()), static_cast<float>(0.4 + 0.2 * d.y()),
          static_cast<float>(0.5 + 0.2 * d.z())};
}

struct AnalyticScene {
  double radius = 0.5;         // sphere radius, world units
  double camera_distance = 2.0;
  Scene scene;
};

// n_views cameras on a tilted ring looking at the origin; images w x h; 2x2 supersampled.
// transparent: the environment is left out instead: the images get an alpha channel (the sphere's
// pixel coverage) and their RGB is composited over scene.background, as the loader does for RGBA.
inline AnalyticScene make_analytic_scene(int n_views, int w, int h, bool transparent = false) {
  AnalyticScene a;
  Camera cam;
  cam.model = CameraModel::Pinhole;
  cam.width = w, cam.height = h;
  cam.fx = cam.fy = 1.1 * w;
  cam.cx = 0.5 * w, cam.cy = 0.5 * h;
  a.scene.cameras.push_back(cam);
  for (int i = 0; i < n_views; ++i) {
    const double phi = 2.0 * M_PI * i / n_views;
    const double elev = 0.3 * std::sin(3.0 * phi);
    const Eigen::Vector3d c = a.camera_distance * Eigen::Vector3d(std::cos(phi) * std::cos(elev), std::sin(elev),
                                                                  std::sin(phi) * std::cos(elev));
    const Eigen::Vector3d z = (-c).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Rigid3d world_from_cam;
    world_from_cam.rotation.col(0) = x, world_from_cam.rotation.col(1) = y, world_from_cam.rotation.col(2) = z;
    world_from_cam.translation = c;
    View v;
    v.name = "view_" + std::to_string(i);
    v.cam_from_world = world_from_cam.inverse();
    a.scene.views.push_back(v);
    Image8 img(w, h);
    std::vector<std::uint8_t> alpha(transparent ? static_cast<size_t>(w) * h : 0);
    for (int py = 0; py < h; ++py)
      for (int px = 0; px < w; ++px) {
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        int covered = 0;
        for (int s = 0; s < 4; ++s) {
          const Eigen::Vector3d d_cam = cam.unproject({px + 0.25 + 0.5 * (s & 1), py + 0.25 + 0.5 * (s >> 1)});
          const Eigen::Vector3d d = (world_from_cam.rotation * d_cam).normalized();
          const double bq = c.dot(d), cq = c.squaredNorm() - a.radius * a.radius;
          const double disc = bq * bq - cq;
          if (disc > 0.0 && -bq - std::sqrt(disc) > 0.0) {
            sum += sphere_albedo(c + (-bq - std::sqrt(disc)) * d);
            ++covered;
          } else {
            sum += transparent ? a.scene.background : environment(d);
          }
        }
        if (transparent) alpha[static_cast<size_t>(py) * w + px] = static_cast<std::uint8_t>(covered * 255 / 4);
        for (int ch = 0; ch < 3; ++ch)
          img.pixel(px, py)[ch] = static_cast<std::uint8_t>(std::lround(sum[ch] / 4.0f * 255.0f));
      }
    a.scene.images.push_back(img);
    a.scene.alpha.push_back(alpha);
  }
  a.scene.work_from_world = compute_work_from_world(a.scene);
  return a;
}

}  // namespace adf::test
