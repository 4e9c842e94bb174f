#include "adf/bake/bake_pair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>

#include "adf/bake/flow_from_depth.h"
#include "adf/bake/ssim.h"
#include "adf/bake/warp.h"
#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/core/stopwatch.h"
#include "adf/geometry/hybrid_occlusion.h"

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

std::vector<float> occlusion_ao(const field::RenderModel& model, const Rigid3d& cam_from_world_j,
                                const std::vector<Eigen::Vector3d>& points_world, double margin_frac) {
  return field_occlusion_ao(model, cam_from_world_j, points_world, margin_frac);
}

BakeStageTimes& BakeStageTimes::operator+=(const BakeStageTimes& o) {
  render += o.render, reprojection += o.reprojection, occlusion += o.occlusion;
  masks += o.masks, foreground += o.foreground;
  return *this;
}

BakedPair bake_pair(const field::RenderModel& model, const Camera& camera, const PosePair& pair,
                    const Image8& texture_source, Pcg32& rng, const BakePairOptions& options) {
  return bake_pair(PairRenderer(model), camera, pair, texture_source, rng, options);
}

BakedPair bake_pair(const PairRenderer& renderer, const Camera& camera, const PosePair& pair,
                    const Image8& texture_source, Pcg32& rng, const BakePairOptions& options, BakeStageTimes* times) {
  return bake_pair(renderer, camera, camera, pair, texture_source, rng, options, times);
}

BakedPair bake_pair(const PairRenderer& renderer, const Camera& camera, const Camera& camera_j, const PosePair& pair,
                    const Image8& texture_source, Pcg32& rng, const BakePairOptions& options, BakeStageTimes* times) {
  options.check();
  ADF_CHECK(options.num_foreground == 0 || (camera_j.width == camera.width && camera_j.height == camera.height),
            "foreground pieces need frames of one size");
  Stopwatch clock;
  BakeStageTimes t;
  const int w = camera.width, h = camera.height;
  const size_t n = static_cast<size_t>(w) * h;
  const field::RenderedView view_i = renderer.render_view(camera, pair.cam_from_world_i);
  const field::RenderedView view_j = renderer.render_view(camera_j, pair.cam_from_world_j);
  t.render = clock.lap();
  DepthReprojection rep =
      flow_from_depth(view_i.depth_z, camera, camera_j, pair.cam_from_world_i, pair.cam_from_world_j);

  // AO_occ along camera j's rays to frame i's points.
  const Rigid3d world_from_cam_i = pair.cam_from_world_i.inverse();
  std::vector<Eigen::Vector3d> points(n);
  parallel_for(0, h, 8, [&](std::int64_t y) {
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      const float z = view_i.depth_z.data[p];
      if (rep.flow.valid[p] && std::isfinite(z) && z > 0.0f)
        points[p] = world_from_cam_i * (camera.pixel_center_ray(x, static_cast<int>(y)) * static_cast<double>(z));
      else
        points[p] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    }
  });
  t.reprojection = clock.lap();
  std::vector<float> ao = renderer.occlusion_ao(pair.cam_from_world_j, points, options.ao_margin_frac);
  t.occlusion = clock.lap();

  // M_ssim on frame j warped to i.
  const ImageF float_i = to_float_image(view_i.rgb);
  const WarpResult warped = warp_bilinear(to_float_image(view_j.rgb), rep.flow);
  ImageF m_ssim = ssim_error_map(ssim(float_i, warped.image).map);
  std::vector<float> m_conf(n), m_dc(n);
  confidence_map(view_i.t_low.data, view_i.t_high.data, m_conf);
  // Z_j' sampled at p_i'; out-of-frame samples are NaN and fail.
  const WarpResult depth_j_at = warp_bilinear(view_j.depth_z, rep.flow);
  std::vector<float> z_j(n);
  for (size_t p = 0; p < n; ++p) z_j[p] = depth_j_at.valid[p] ? depth_j_at.image.data[p] : kNaN;
  depth_consistency_map(z_j, rep.depth_z_in_j, m_dc);
  // M_mb over the background's flow: every pixel whose ray found a surface has a value.
  std::vector<std::uint8_t> has_flow(n);
  for (size_t p = 0; p < n; ++p) has_flow[p] = std::isfinite(view_i.depth_z.data[p]) ? 1 : 0;
  std::vector<float> m_mb(n);
  motion_boundary_map(w, h, rep.flow.uv, has_flow, m_mb);

  // The metrics by Mask; foreground pieces below overwrite them where they cover or occlude.
  std::array<std::vector<float>, kNumMasks> metrics;
  metrics[static_cast<int>(Mask::kOcc)] = std::move(ao);
  metrics[static_cast<int>(Mask::kSsim)] = std::move(m_ssim.data);
  metrics[static_cast<int>(Mask::kConf)] = std::move(m_conf);
  metrics[static_cast<int>(Mask::kDc)] = std::move(m_dc);
  metrics[static_cast<int>(Mask::kMb)] = std::move(m_mb);
  MaskInputs inputs;
  for (int k = 0; k < kNumMasks; ++k) inputs.metrics[k] = metrics[k];
  inputs.in_frame = rep.flow.valid;
  const MaskResult combined = combine_masks(n, inputs, options.thresholds);
  t.masks = clock.lap();

  BakedPair out;
  out.frame_i = view_i.rgb;
  out.frame_j = view_j.rgb;
  out.flow = rep.flow;
  out.flow.valid = combined.valid;
  out.has_flow = std::move(has_flow);
  std::vector<float> fg_alpha(n, 0.0f);
  std::vector<float>& ao_occ = metrics[static_cast<int>(Mask::kOcc)];
  std::vector<std::uint8_t> occluded(n);  // this piece covers the pixel's target in frame j
  for (int k = 0; k < options.num_foreground; ++k) {
    const Foreground piece = make_foreground(rng, w, h, texture_source, options.foreground);
    const ForegroundCoverage cov = rasterize_foreground(piece);
    composite_foreground(piece, cov, out.frame_i, out.frame_j);
    // Background pixels whose target the piece covers in frame j are occluded (AO 1), whatever
    // the other masks said, so that the stored channels alone reproduce every mask's decision.
    std::fill(occluded.begin(), occluded.end(), std::uint8_t{0});
    apply_foreground_flow(piece, cov, out.flow, rep.tau, occluded);
    for (size_t p = 0; p < n; ++p) {
      fg_alpha[p] = std::max(fg_alpha[p], cov.alpha_i[p]);
      if (occluded[p] && out.has_flow[p]) ao_occ[p] = 1.0f;
      if (cov.alpha_i[p] >= 0.5f) {  // the piece's own flow is exact: every mask passes it
        out.has_flow[p] = 1;
        for (std::vector<float>& metric : metrics) metric[p] = 0.0f;
      }
    }
  }

  out.masks = ImageF(w, h, kMaskChannels);
  out.masks.channel_names.assign(kMaskChannelNames.begin(), kMaskChannelNames.end());
  for (size_t p = 0; p < n; ++p) {
    float* m = out.masks.data.data() + p * kMaskChannels;
    for (int k = 0; k < kNumMasks; ++k) m[k] = metrics[k][p];
    m[kForegroundChannel] = fg_alpha[p];
    m[kValidChannel] = out.flow.valid[p] ? 1.0f : 0.0f;
  }
  out.depth_i = single_channel(w, h, "Z");
  out.depth_i.data = view_i.depth_z.data;
  out.depth_j = single_channel(w, h, "Z");
  out.depth_j.data = view_j.depth_z.data;
  out.tau = single_channel(w, h, "tau");
  out.tau.data = rep.tau;
  t.foreground = clock.lap();
  if (times) *times += t;
  return out;
}

}  // namespace adf::bake
