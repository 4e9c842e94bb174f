// Two registrations of one capture compared (adf pose's benchmark): the views both hold, matched
// by image name (file name, so that `images/0001.png` and `0001.png` match), the camera centres of
// B aligned to A's by the least-squares similarity (Umeyama), and the centres' and orientations'
// disagreement after it, relative to A's extent (the diagonal of its camera centres' bounding box).
//   build/bench/adf_pose_compare REFERENCE CANDIDATE [--json FILE]
// REFERENCE / CANDIDATE: anything `adf info` reads (a COLMAP model, an adf pose scene, a
// transforms.json such as adf synth's exact poses).
#include <CLI/CLI.hpp>
// GCC 12 reports Eigen's umeyama as reading past a vector (a 3-vector assigned into a 4x4 block
// with AVX packets, -Warray-bounds) and, on AVX-512 CPUs, its 3xN product's packed transpose as
// using an uninitialised register (_mm512_unpack*_pd, -Wmaybe-uninitialized): known false
// positives of GCC 12; nothing else here warns.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Geometry>
#pragma GCC diagnostic pop
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "adf/core/scene.h"

namespace {

adf::Scene load_poses(const std::string& path) {
  adf::SceneLoadOptions o;
  o.load_images = false;
  o.missing_images = adf::MissingImages::Ignore;
  return adf::load_scene(path, o);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Camera centres of two registrations of one capture, after a similarity alignment"};
  std::string reference, candidate, json_file;
  app.add_option("REFERENCE", reference)->required();
  app.add_option("CANDIDATE", candidate)->required();
  app.add_option("--json", json_file, "Also write the figures as JSON");
  CLI11_PARSE(app, argc, argv);
  try {
    const adf::Scene a = load_poses(reference), b = load_poses(candidate);
    std::map<std::string, const adf::View*> by_name;
    for (const adf::View& v : b.views) by_name[std::filesystem::path(v.name).filename().string()] = &v;
    std::vector<const adf::View*> va, vb;
    for (const adf::View& v : a.views) {
      const auto it = by_name.find(std::filesystem::path(v.name).filename().string());
      if (it != by_name.end()) va.push_back(&v), vb.push_back(it->second);
    }
    const int n = static_cast<int>(va.size());
    if (n < 3) throw std::runtime_error("fewer than 3 views in common");
    Eigen::Matrix3Xd ca(3, n), cb(3, n);
    for (int k = 0; k < n; ++k) {
      ca.col(k) = adf::camera_center(va[static_cast<size_t>(k)]->cam_from_world);
      cb.col(k) = adf::camera_center(vb[static_cast<size_t>(k)]->cam_from_world);
    }
    const Eigen::Matrix4d a_from_b = Eigen::umeyama(cb, ca, true);
    const double scale = a_from_b.topLeftCorner<3, 3>().col(0).norm();
    const Eigen::Matrix3d rotation = a_from_b.topLeftCorner<3, 3>() / scale;
    Eigen::Vector3d lo = ca.rowwise().minCoeff(), hi = ca.rowwise().maxCoeff();
    const double extent = (hi - lo).norm();
    std::vector<double> centre_error, angle_error_deg;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d aligned = scale * rotation * cb.col(k) + a_from_b.topRightCorner<3, 1>();
      centre_error.push_back((aligned - ca.col(k)).norm() / extent);
      // Orientation: world_from_cam of B carried into A's frame, against A's.
      const Eigen::Matrix3d ra = va[static_cast<size_t>(k)]->cam_from_world.rotation.transpose();
      const Eigen::Matrix3d rb = rotation * vb[static_cast<size_t>(k)]->cam_from_world.rotation.transpose();
      const double c = std::clamp(((ra.transpose() * rb).trace() - 1.0) / 2.0, -1.0, 1.0);
      angle_error_deg.push_back(std::acos(c) * 180.0 / M_PI);
    }
    const double median = quantile(centre_error, 0.5), p95 = quantile(centre_error, 0.95);
    const double worst = *std::max_element(centre_error.begin(), centre_error.end());
    std::printf("views: reference %zu, candidate %zu, in common %d\n", a.views.size(), b.views.size(), n);
    std::printf("camera centre error / reference extent (%.4g): median %.4f%%, p95 %.4f%%, max %.4f%%\n", extent,
                100.0 * median, 100.0 * p95, 100.0 * worst);
    std::printf("orientation error: median %.4f deg, max %.4f deg\n", quantile(angle_error_deg, 0.5),
                *std::max_element(angle_error_deg.begin(), angle_error_deg.end()));
    if (!json_file.empty()) {
      std::ofstream out(json_file);
      out << "{\"reference_views\": " << a.views.size() << ", \"candidate_views\": " << b.views.size()
          << ", \"common_views\": " << n << ", \"extent\": " << extent << ", \"centre_error_median\": " << median
          << ", \"centre_error_p95\": " << p95 << ", \"centre_error_max\": " << worst
          << ", \"orientation_error_median_deg\": " << quantile(angle_error_deg, 0.5) << "}\n";
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "adf_pose_compare: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
