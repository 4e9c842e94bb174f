#include "adf/bake/bake_pair.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "adf/bake/flow_from_depth.h"
#include "adf/bake/ssim.h"
#include "adf/bake/warp.h"
#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/field_renderer.h"
#include "adf/field/ray_marcher.h"
#include "adf/field/volume_render.h"

namespace adf::bake {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

ImageF single_channel(int w, int h, const std::string& name) {
  ImageF img(w, h, 1);
  img.channel_names = {name};
  return img;
}

}  // namespace

void BakePairOptions::check() const {
  thresholds.check();
  if (num_foreground < 0 || num_foreground > 16) throw_input_error("bake options", "foreground", "expected 0..16 pieces");
  foreground.check();
  if (!(ao_margin_frac >= 0.0 && ao_margin_frac < 0.5))
    throw_input_error("bake options", "ao_margin_frac", "expected in [0, 0.5)");
}

Camera bake_camera(const Camera& camera, int width, int height) {
  Camera c;
  c.model = CameraModel::Pinhole;
  c.width = width > 0 ? width : camera.width;
  c.height = height > 0 ? height : camera.height;
  const double sx = static_cast<double>(c.width) / camera.width, sy = static_cast<double>(c.height) / camera.height;
  c.fx = camera.fx * sx, c.fy = camera.fy * sy;
  c.cx = camera.cx * sx, c.cy = camera.cy * sy;
  return c;
}

std::vector<float> occlusion_ao(const field::Model& model, const Rigid3d& cam_from_world_j,
                                const std::vector<Eigen::Vector3d>& points_world, double margin_frac) {
  std::vector<float> ao(points_world.size(), 1.0f);
  const Eigen::Vector3d origin_d = model.work_from_world * camera_center(cam_from_world_j);
  const Eigen::Vector3f origin = origin_d.cast<float>();
  const std::int64_t n = static_cast<std::int64_t>(points_world.size());
  const std::int64_t chunk = 256;
  parallel_for(0, (n + chunk - 1) / chunk, 1, [&](std::int64_t c) {
    const std::int64_t begin = c * chunk, end = std::min(n, begin + chunk);
    const int cap = model.march.max_samples_per_ray;
    std::vector<float> t_start, t_end, pos, sigma;
    std::vector<std::int64_t> offset{0};
    std::vector<std::int64_t> owners;
    for (std::int64_t p = begin; p < end; ++p) {
      if (!points_world[p].allFinite()) continue;
      const Eigen::Vector3d to_point = model.work_from_world * points_world[p] - origin_d;
      const double dist = to_point.norm();
      if (dist <= 0.0) continue;
      const Eigen::Vector3f dir = (to_point / dist).cast<float>();
      const auto t_far = static_cast<float>(dist * (1.0 - margin_frac));
      const std::int64_t base = offset.back();
      t_start.resize(base + cap), t_end.resize(base + cap), pos.resize((base + cap) * 3);
      int k = 0;
      if (t_far > model.march.t_near)
        k = field::march_ray(origin, dir, model.march.t_near, t_far, 0.0f, &model.occupancy, model.march,
                             {t_start.data() + base, t_end.data() + base, pos.data() + base * 3, cap});
      offset.push_back(base + k);
      owners.push_back(p);
    }
    const std::int64_t total = offset.back();
    sigma.resize(total);
    if (total > 0) model.density_work(pos.data(), static_cast<int>(total), sigma.data());
    for (size_t r = 0; r < owners.size(); ++r) {
      const std::int64_t b = offset[r], cnt = offset[r + 1] - offset[r];
      const float t = cnt > 0 ? field::ray_transmittance<float>(static_cast<int>(cnt), sigma.data() + b,
                                                                 t_start.data() + b, t_end.data() + b)
                              : 1.0f;
      ao[owners[r]] = 1.0f - t;
    }
  });
  return ao;
}

BakedPair bake_pair(const field::Model& model, const Camera& camera, const PosePair& pair,
                    const Image8& texture_source, Pcg32& rng, const BakePairOptions& options) {
  options.check();
  const int w = camera.width, h = camera.height;
  const size_t n = static_cast<size_t>(w) * h;
  const field::RenderedView view_i = field::render_view(model, camera, pair.cam_from_world_i);
  const field::RenderedView view_j = field::render_view(model, camera, pair.cam_from_world_j);
  DepthReprojection rep =
      flow_from_depth(view_i.depth_z, camera, camera, pair.cam_from_world_i, pair.cam_from_world_j);

  // AO_occ along camera j's rays to frame i's points.
  const Rigid3d world_from_cam_i = pair.cam_from_world_i.inverse();
  std::vector<Eigen::Vector3d> points(n, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      const float z = view_i.depth_z.data[p];
      if (rep.flow.valid[p] && std::isfinite(z) && z > 0.0f)
        points[p] = world_from_cam_i * (camera.pixel_center_ray(x, y) * static_cast<double>(z));
    }
  std::vector<float> ao = occlusion_ao(model, pair.cam_from_world_j, points, options.ao_margin_frac);

  // M_ssim on frame j warped to i.
  const ImageF float_i = to_float_image(view_i.rgb);
  const WarpResult warped = warp_bilinear(to_float_image(view_j.rgb), rep.flow);
  const ImageF m_ssim = ssim_error_map(ssim(float_i, warped.image).map);
  std::vector<float> m_conf(n), m_dc(n);
  confidence_map(view_i.t_low.data, view_i.t_high.data, m_conf);
  // Z_j' sampled at p_i'; out-of-frame samples are NaN and fail.
  const WarpResult depth_j_at = warp_bilinear(view_j.depth_z, rep.flow);
  std::vector<float> z_j(n);
  for (size_t p = 0; p < n; ++p) z_j[p] = depth_j_at.valid[p] ? depth_j_at.image.data[p] : kNaN;
  depth_consistency_map(z_j, rep.depth_z_in_j, m_dc);

  MaskInputs inputs;
  inputs.ao_occ = ao;
  inputs.m_ssim = m_ssim.data;
  inputs.m_conf = m_conf;
  inputs.m_dc = m_dc;
  inputs.in_frame = rep.flow.valid;
  const MaskResult combined = combine_masks(n, inputs, options.thresholds);

  BakedPair out;
  out.frame_i = view_i.rgb;
  out.frame_j = view_j.rgb;
  out.flow = rep.flow;
  out.flow.valid = combined.valid;
  out.has_flow.assign(n, 0);
  for (size_t p = 0; p < n; ++p) out.has_flow[p] = std::isfinite(view_i.depth_z.data[p]) ? 1 : 0;
  std::vector<float> fg_alpha(n, 0.0f);
  std::vector<float> m_ssim_v = m_ssim.data;
  for (int k = 0; k < options.num_foreground; ++k) {
    const Foreground piece = make_foreground(rng, w, h, texture_source, options.foreground);
    const ForegroundCoverage cov = rasterize_foreground(piece);
    composite_foreground(piece, cov, out.frame_i, out.frame_j);
    const std::vector<std::uint8_t> before = out.flow.valid;
    apply_foreground_flow(piece, cov, out.flow, rep.tau);
    for (size_t p = 0; p < n; ++p) {
      fg_alpha[p] = std::max(fg_alpha[p], cov.alpha_i[p]);
      if (cov.alpha_i[p] >= 0.5f) {
        out.has_flow[p] = 1;
        ao[p] = 0.0f, m_ssim_v[p] = 0.0f, m_conf[p] = 0.0f, m_dc[p] = 0.0f;
      } else if (cov.alpha_i[p] <= 0.0f && before[p] && !out.flow.valid[p]) {
        ao[p] = 1.0f;  // the piece covers this pixel's target in frame j
      }
    }
  }

  out.masks = ImageF(w, h, 6);
  out.masks.channel_names = {"AO", "M_ssim", "M_conf", "M_dc", "foreground", "valid"};
  for (size_t p = 0; p < n; ++p) {
    float* m = out.masks.data.data() + p * 6;
    m[0] = ao[p], m[1] = m_ssim_v[p], m[2] = m_conf[p], m[3] = m_dc[p], m[4] = fg_alpha[p];
    m[5] = out.flow.valid[p] ? 1.0f : 0.0f;
  }
  out.depth_i = single_channel(w, h, "Z");
  out.depth_i.data = view_i.depth_z.data;
  out.depth_j = single_channel(w, h, "Z");
  out.depth_j.data = view_j.depth_z.data;
  out.tau = single_channel(w, h, "tau");
  out.tau.data = rep.tau;
  return out;
}

}  // namespace adf::bake
