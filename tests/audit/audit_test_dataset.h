#pragma once
// A tiny analytic scene and datasets built from it by direct file writes (no model, no bake):
// a wall at world z = 5 and a square occluder at z = 3 (|x|, |y| <= 0.5), seen by camera i at
// the origin and camera j 0.3 to its right (OpenCV axes, world = camera i). Depth, flow and
// visibility are computed analytically here, independently of the audit's Embree ray casts.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "adf/bake/flow_field.h"
#include "adf/bake/flow_io.h"
#include "adf/bake/masks.h"
#include "adf/core/atomic_file.h"
#include "adf/core/camera.h"
#include "adf/core/image.h"
#include "adf/core/pose.h"
#include "adf/geometry/mesh_io.h"

namespace adf::test {

struct AnalyticScene {
  static constexpr int kWidth = 64, kHeight = 48;
  static constexpr double kWallZ = 5.0, kOccluderZ = 3.0, kOccluderHalf = 0.5, kBaseline = 0.3;

  static Camera camera() {
    Camera c;
    c.width = kWidth;
    c.height = kHeight;
    c.fx = c.fy = 50.0;
    c.cx = 32.0;
    c.cy = 24.0;
    return c;
  }
  static Rigid3d cam_from_world_i() { return {}; }
  static Rigid3d cam_from_world_j() { return {Eigen::Matrix3d::Identity(), Eigen::Vector3d(-kBaseline, 0.0, 0.0)}; }

  static TriangleMesh mesh() {
    TriangleMesh m;
    const float w = 20.0f, o = static_cast<float>(kOccluderHalf);
    const float zw = static_cast<float>(kWallZ), zo = static_cast<float>(kOccluderZ);
    m.vertices = {{-w, -w, zw}, {w, -w, zw}, {w, w, zw}, {-w, w, zw}, {-o, -o, zo}, {o, -o, zo}, {o, o, zo}, {-o, o, zo}};
    m.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 6, 5}, {4, 7, 6}};
    return m;
  }

  static bool on_occluder(const Eigen::Vector3d& p) {
    return std::abs(p.x()) <= kOccluderHalf && std::abs(p.y()) <= kOccluderHalf;
  }
  // The first surface along pixel (x, y)'s ray from camera i, in the world frame.
  static Eigen::Vector3d point(int x, int y) {
    const Eigen::Vector3d d((x + 0.5 - 32.0) / 50.0, (y + 0.5 - 24.0) / 50.0, 1.0);
    return on_occluder(d * kOccluderZ) ? Eigen::Vector3d(d * kOccluderZ) : Eigen::Vector3d(d * kWallZ);
  }
  static Eigen::Vector2d flow(int x, int y) {
    const Eigen::Vector2d target = camera().project(cam_from_world_j() * point(x, y));
    return target - Eigen::Vector2d(x + 0.5, y + 0.5);
  }
  static bool in_frame(double tx, double ty) { return tx >= 0.0 && ty >= 0.0 && tx < kWidth && ty < kHeight; }
  static bool truly_in_frame_j(int x, int y) {
    const Eigen::Vector2d f = flow(x, y);
    return in_frame(x + 0.5 + f.x(), y + 0.5 + f.y());
  }
  // In frame j and the segment from camera j's centre to the point does not cross the occluder.
  static bool visible_in_j(int x, int y) {
    if (!truly_in_frame_j(x, y)) return false;
    const Eigen::Vector3d p = point(x, y);
    if (p.z() <= kOccluderZ) return true;
    const Eigen::Vector3d c(kBaseline, 0.0, 0.0);
    const Eigen::Vector3d crossing = c + (p - c) * (kOccluderZ / p.z());
    return !on_occluder(crossing);
  }
};

// Per-pixel labels of one pair as the bake would write them.
struct TestLabels {
  bake::FlowField flow;              // valid = labelled
  std::vector<float> ao, m_ssim, m_conf, m_dc, foreground;

  std::size_t index(int x, int y) const { return flow.index(x, y); }
  // valid = labelled, target in frame and every mask below its threshold (the bake's rule).
  std::vector<float> valid(const bake::MaskThresholds& th = {}) const {
    std::vector<float> v(flow.num_pixels(), 0.0f);
    for (int y = 0; y < flow.height; ++y)
      for (int x = 0; x < flow.width; ++x) {
        const std::size_t p = index(x, y);
        const bool in = AnalyticScene::in_frame(x + 0.5 + static_cast<double>(flow.u(x, y)),
                                                y + 0.5 + static_cast<double>(flow.v(x, y)));
        const bool ok = flow.is_valid(x, y) && in && ao[p] < th[bake::Mask::kOcc] &&
                        m_ssim[p] < th[bake::Mask::kSsim] && m_conf[p] < th[bake::Mask::kConf] &&
                        m_dc[p] < th[bake::Mask::kDc];
        v[p] = ok ? 1.0f : 0.0f;
      }
    return v;
  }
};

// Labels from the exact analytic depth: exact flow, AO = 1 exactly where the point is not
// visible in frame j, the other masks 0, no foreground.
inline TestLabels exact_labels() {
  using S = AnalyticScene;
  TestLabels l;
  l.flow = bake::FlowField(S::kWidth, S::kHeight, true);
  const std::size_t n = l.flow.num_pixels();
  l.ao.assign(n, 0.0f);
  l.m_ssim.assign(n, 0.0f);
  l.m_conf.assign(n, 0.0f);
  l.m_dc.assign(n, 0.0f);
  l.foreground.assign(n, 0.0f);
  for (int y = 0; y < S::kHeight; ++y)
    for (int x = 0; x < S::kWidth; ++x) {
      const Eigen::Vector2d f = S::flow(x, y);
      l.flow.set(x, y, static_cast<float>(f.x()), static_cast<float>(f.y()));
      l.ao[l.index(x, y)] = S::visible_in_j(x, y) ? 0.0f : 1.0f;
    }
  return l;
}

inline nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

// Writes the dataset layout of docs/format.md (frames, KITTI and .flo flows, masks, manifest)
// for the given pairs, all of the analytic scene; and the scene as scene_dir/mesh.ply.
// format_version: 1 (masks/<id>.exr without M_mb), 2 (the same with M_mb 0 everywhere) or 3 (one
// file a mask, masks/<id>_<name>.exr with channel Y, M_mb 0 everywhere).
inline void write_test_dataset(const std::filesystem::path& dir, const std::vector<TestLabels>& pairs,
                               const bake::MaskThresholds& th = {}, int format_version = 1) {
  namespace fs = std::filesystem;
  using S = AnalyticScene;
  for (const char* sub : {"image_2", "flow_occ", "flow", "masks", "manifest"}) fs::create_directories(dir / sub);
  nlohmann::json entries = nlohmann::json::array();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    std::string id = std::to_string(k);
    id.insert(0, 6 - std::min<std::size_t>(6, id.size()), '0');
    const TestLabels& l = pairs[k];
    Image8 frame(S::kWidth, S::kHeight);
    for (int y = 0; y < S::kHeight; ++y)
      for (int x = 0; x < S::kWidth; ++x) {
        std::uint8_t* px = frame.pixel(x, y);
        px[0] = static_cast<std::uint8_t>(4 * x), px[1] = static_cast<std::uint8_t>(5 * y);
        px[2] = S::point(x, y).z() < 4.0 ? 200 : 40;
      }
    const std::vector<float> valid = l.valid(th);
    bake::FlowField kitti = l.flow;
    for (std::size_t p = 0; p < valid.size(); ++p) kitti.valid[p] = valid[p] > 0.5f;
    std::vector<std::string> names = {"AO", "M_ssim", "M_conf", "M_dc", "foreground", "valid"};
    const std::vector<float> zeros(valid.size(), 0.0f);
    std::vector<const std::vector<float>*> values = {&l.ao,   &l.m_ssim,     &l.m_conf,
                                                     &l.m_dc, &l.foreground, &valid};
    if (format_version >= 2) names.push_back("M_mb"), values.push_back(&zeros);
    nlohmann::json files = {{"frame_i", "image_2/" + id + "_10.png"},
                            {"frame_j", "image_2/" + id + "_11.png"},
                            {"flow_kitti", "flow_occ/" + id + "_10.png"},
                            {"flow_flo", "flow/" + id + ".flo"}};
    if (format_version >= 3) {
      for (std::size_t c = 0; c < names.size(); ++c) {
        ImageF plane(S::kWidth, S::kHeight, 1);
        plane.channel_names = {"Y"};
        plane.data = *values[c];
        const std::string path = "masks/" + id + "_" + names[c] + ".exr";
        write_exr(dir / path, plane);
        files["masks"][names[c]] = path;
      }
    } else {
      const int nc = static_cast<int>(names.size());
      ImageF masks(S::kWidth, S::kHeight, nc);
      masks.channel_names = names;
      for (std::size_t p = 0; p < valid.size(); ++p)
        for (int c = 0; c < nc; ++c)
          masks.data[p * static_cast<std::size_t>(nc) + static_cast<std::size_t>(c)] = (*values[c])[p];
      files["masks"] = "masks/" + id + ".exr";
      write_exr(dir / files["masks"].get<std::string>(), masks);
    }
    write_png(dir / files["frame_i"].get<std::string>(), frame);
    write_png(dir / files["frame_j"].get<std::string>(), frame);
    bake::write_flow_kitti_png(dir / files["flow_kitti"].get<std::string>(), kitti);
    bake::write_flow_flo(dir / files["flow_flo"].get<std::string>(), l.flow);
    const nlohmann::json entry = {{"id", id},
                                  {"width", S::kWidth},
                                  {"height", S::kHeight},
                                  {"K_i", matrix_json(S::camera().K())},
                                  {"K_j", matrix_json(S::camera().K())},
                                  {"cam_from_world_i", matrix_json(S::cam_from_world_i().matrix())},
                                  {"cam_from_world_j", matrix_json(S::cam_from_world_j().matrix())},
                                  {"files", files}};
    write_text_atomically(dir / "manifest" / (id + ".json"), entry.dump(2));
    entries.push_back(entry);
  }
  nlohmann::json thresholds = {{"occ", th[bake::Mask::kOcc]},
                                {"ssim", th[bake::Mask::kSsim]},
                                {"conf", th[bake::Mask::kConf]},
                                {"dc", th[bake::Mask::kDc]}};
  if (format_version >= 2) thresholds["mb"] = th[bake::Mask::kMb];
  const nlohmann::json manifest = {{"format", {{"name", "adf-flow-dataset"}, {"version", format_version}}},
                                   {"thresholds", thresholds},
                                   {"foreground_pieces", 0},
                                   {"num_pairs", pairs.size()},
                                   {"pairs", entries}};
  write_text_atomically(dir / "manifest.json", manifest.dump(2));
}

inline void write_test_scene(const std::filesystem::path& scene_dir) {
  std::filesystem::create_directories(scene_dir);
  write_mesh(scene_dir / "mesh.ply", AnalyticScene::mesh());
}

}  // namespace adf::test
