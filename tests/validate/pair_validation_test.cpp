// Scoring a pair against photos, on the synthetic scene where the exact labels are known: the
// exact labels give the smallest warp error the photos allow, and wrong ones a clearly larger one.
#include "adf/validate/pair_validation.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>

#include "adf/bake/flow_from_depth.h"
#include "adf/bake/ssim.h"
#include "adf/core/error.h"
#include "adf/geometry/embree_scene.h"
#include "adf/synth/renderer.h"
#include "adf/synth/synth_scene.h"

namespace adf::validate {
namespace {

struct SynthPair {
  Camera camera;
  Rigid3d pose_i, pose_j;
  RenderedView i, j;
};

// Neighbouring views of the default scene's camera orbit (64 views: ~5.6 degrees apart).
const SynthPair& synth_pair() {
  static const SynthPair pair = [] {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    SynthOptions o;
    o.width = 160, o.height = 120, o.samples = 8;
    const SynthScene scene = build_synth_scene(o);
    const EmbreeScene embree(scene.mesh);
    RenderOptions r;
    r.samples = 8;
    SynthPair p;
    p.camera = scene.camera;
    p.pose_i = scene.cam_from_world[10];
    p.pose_j = scene.cam_from_world[11];
    p.i = render_view(scene, embree, 10, r);
    p.j = render_view(scene, embree, 11, r);
    return p;
  }();
  return pair;
}

// Labels from frame i's exact depth times depth_scale, valid where the point is truly visible in
// frame j (its depth there agrees with frame j's exact depth at the target, 1%), plus a shift.
bake::FlowField labels_from_depth(const SynthPair& p, double depth_scale, float shift_u = 0.0f) {
  bake::DepthReprojection exact = bake::flow_from_depth(p.i.depth_z, p.camera, p.camera, p.pose_i, p.pose_j);
  ImageF depth = p.i.depth_z;
  for (float& z : depth.data) z = static_cast<float>(static_cast<double>(z) * depth_scale);
  bake::DepthReprojection rep = bake::flow_from_depth(depth, p.camera, p.camera, p.pose_i, p.pose_j);
  bake::FlowField labels = rep.flow;
  const int w = p.camera.width, h = p.camera.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t q = exact.flow.index(x, y);
      labels.uv[2 * q] += shift_u;
      bool visible = false;
      if (exact.flow.valid[q]) {
        const int tx = static_cast<int>(x + 0.5 + static_cast<double>(exact.flow.u(x, y)));
        const int ty = static_cast<int>(y + 0.5 + static_cast<double>(exact.flow.v(x, y)));
        const float zj = p.j.depth_z.at(tx, ty);
        visible = std::abs(zj - exact.depth_z_in_j[q]) < 0.01f * zj;
      }
      const double lx = x + 0.5 + static_cast<double>(labels.u(x, y));
      const double ly = y + 0.5 + static_cast<double>(labels.v(x, y));
      labels.valid[q] = visible && lx >= 0 && ly >= 0 && lx < w && ly < h;
    }
  return labels;
}

ImageF as_float(const Image8& img) { return bake::to_float_image(img); }

ValidationMetrics score(const SynthPair& p, const bake::FlowField& labels, const ClassicalFlow& classical) {
  const ImageF ri = as_float(p.i.image), rj = as_float(p.j.image);
  const std::vector<std::uint8_t> inside(labels.num_pixels(), 1);
  PairInputs in;
  in.real_i = &ri, in.inside_i = inside;
  in.real_j = &rj, in.inside_j = inside;
  in.render_i = &p.i.image;
  in.labels = &labels;
  in.classical = &classical;
  return metrics_from_sums(score_pair(in).sums);
}

TEST(PairValidation, ExactLabelsGiveTheSmallestWarpError) {
  const SynthPair& p = synth_pair();
  const ClassicalFlow classical = classical_flow(as_float(p.i.image), as_float(p.j.image));
  const ValidationMetrics exact = score(p, labels_from_depth(p, 1.0), classical);
  const ValidationMetrics far = score(p, labels_from_depth(p, 1.15), classical);
  const ValidationMetrics near = score(p, labels_from_depth(p, 1.0 / 1.15), classical);
  const ValidationMetrics shifted = score(p, labels_from_depth(p, 1.0, 0.5f), classical);
  // The pair moves several pixels (the target range of adf validate is 3-40 px).
  EXPECT_GT(exact.motion_median_px, 3.0);
  EXPECT_LT(exact.motion_median_px, 40.0);
  EXPECT_GT(exact.valid_fraction, 0.7);
  // The exact labels' warp error is what the photos allow: resampling of two anti-aliased
  // 8-bit renders (measured ~1.5 levels); 3 levels leave room for another texture seed.
  EXPECT_LT(exact.warp_error, 3.0);
  EXPECT_LT(exact.ssim_error, 0.1);
  // A depth 15% off moves these targets by ~1 px or more: a clearly larger error both ways.
  EXPECT_GT(far.warp_error, 1.5 * exact.warp_error);
  EXPECT_GT(near.warp_error, 1.5 * exact.warp_error);
  EXPECT_GT(far.ssim_error, exact.ssim_error);
  // Half a pixel off is also worse, and zero flow far worse.
  EXPECT_GT(shifted.warp_error, 1.2 * exact.warp_error);
  EXPECT_GT(exact.warp_error_zero_flow, 3.0 * exact.warp_error);
  // The classical flow agrees with the exact labels where it is consistent (0.6 px: DIS's medium
  // preset on these small 160 x 120 photos, measured 0.45), but errs elsewhere (edges,
  // occlusions): the exact labels warp better than it on the same pixels (measured ratio 0.29).
  EXPECT_LT(exact.label_vs_classical_median_px, 0.6);
  EXPECT_GT(exact.consistent_fraction, 0.5);
  EXPECT_LT(exact.warp_error_ratio, 1.0);
  EXPECT_GT(far.label_vs_classical_median_px, exact.label_vs_classical_median_px + 0.2);
  // The photo against itself as the "render": a perfect score (float rounding only).
  EXPECT_GT(exact.psnr, 99.0);
  std::printf("exact: warp %.3f (classical %.3f, zero %.3f), 1-SSIM %.4f, |l-c| %.3f px, motion %.1f px, valid %.3f\n"
              "depth x1.15: warp %.3f, x1/1.15: %.3f, +0.5 px: %.3f\n",
              exact.warp_error, exact.warp_error_classical, exact.warp_error_zero_flow, exact.ssim_error,
              exact.label_vs_classical_median_px, exact.motion_median_px, exact.valid_fraction, far.warp_error,
              near.warp_error, shifted.warp_error);
}

TEST(PairValidation, ImagesAndMismatchedInputs) {
  const SynthPair& p = synth_pair();
  const ClassicalFlow classical = classical_flow(as_float(p.i.image), as_float(p.j.image));
  const bake::FlowField labels = labels_from_depth(p, 1.0);
  const ImageF ri = as_float(p.i.image), rj = as_float(p.j.image);
  const std::vector<std::uint8_t> inside(labels.num_pixels(), 1);
  PairInputs in;
  in.real_i = &ri, in.inside_i = inside;
  in.real_j = &rj, in.inside_j = inside;
  in.render_i = &p.i.image;
  in.labels = &labels;
  in.classical = &classical;
  const PairScore s = score_pair(in);
  EXPECT_EQ(s.images.real_i.rgb, p.i.image.rgb);  // float of 8-bit, back to 8-bit: unchanged
  EXPECT_EQ(s.images.real_j_warped.width, 160);
  EXPECT_EQ(s.images.error.height, 120);
  size_t white = 0;
  for (size_t q = 0; q < labels.num_pixels(); ++q) white += s.images.valid.rgb[3 * q] == 255;
  EXPECT_EQ(white, s.sums.valid);
  // Evaluated pixels never exceed valid ones; a pixel photo i does not cover is not evaluated.
  EXPECT_LE(s.sums.evaluated, s.sums.valid);
  std::vector<std::uint8_t> half(inside.size(), 1);
  std::fill(half.begin(), half.begin() + static_cast<std::ptrdiff_t>(half.size() / 2), std::uint8_t{0});
  in.inside_i = half;
  EXPECT_LT(score_pair(in).sums.evaluated, s.sums.evaluated);
  const std::vector<std::uint8_t> wrong_size(10, 1);
  in.inside_i = wrong_size;
  EXPECT_THROW(score_pair(in), InputError);
}

}  // namespace
}  // namespace adf::validate
