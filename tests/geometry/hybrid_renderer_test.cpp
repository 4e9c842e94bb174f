#include "adf/geometry/hybrid_renderer.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "adf/core/error.h"
#include "adf/field/trainer.h"
#include "adf/geometry/model_mesh.h"
#include "field/analytic_scene.h"

namespace adf {
namespace {

struct SphereFixture {
  test::AnalyticScene scene;
  std::unique_ptr<field::Trainer> trainer;
  TriangleMesh mesh_world;
  // The trained model after one occupancy update: a pruned grid (the 150 steps end before the
  // trainer's first update, so the trained model's grid still has every cell occupied).
  std::unique_ptr<field::Model> pruned;
  // What the renderers read: both models as they are (RenderModel::borrow).
  std::optional<field::RenderModel> trained_view, pruned_view;
};

// The analytic sphere trained briefly (as tests/field/trainer_test.cpp) and its extracted mesh,
// once per run.
const SphereFixture& sphere() {
  static const std::unique_ptr<SphereFixture> f = [] {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    auto s = std::make_unique<SphereFixture>();
    s->scene = test::make_analytic_scene(12, 48, 36);
    field::FieldConfig config;
    config.n_levels = 8;
    config.log2_hashmap_size = 15;
    config.finest_resolution_base = 256.0;
    field::TrainOptions options;
    options.steps = 150;
    options.target_samples_per_step = 1 << 14;
    options.threads = 2;
    options.seed = 7;
    s->trainer = std::make_unique<field::Trainer>(s->scene.scene, config, options);
    s->trainer->train();
    ModelMeshOptions mesh_options;
    mesh_options.resolution = 96;
    mesh_options.colors = false;
    s->mesh_world = extract_model_mesh(s->trainer->model(), mesh_options);
    s->pruned = std::make_unique<field::Model>(s->trainer->model());
    s->pruned->occupancy.update(s->pruned->density_fn());
    s->trained_view = field::RenderModel::borrow(s->trainer->model());
    s->pruned_view = field::RenderModel::borrow(*s->pruned);
    return s;
  }();
  return *f;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// View v of the sphere scene rendered by the hybrid renderer and by the reference.
struct BothPaths {
  field::RenderedView fast, ref;
  HybridStats stats;
};

BothPaths render_both(const HybridRenderer& hybrid, const field::RenderModel& model, const SphereFixture& f,
                      int v) {
  const Camera& camera = f.scene.scene.camera_of(v);
  const Rigid3d& pose = f.scene.scene.views[static_cast<size_t>(v)].cam_from_world;
  BothPaths b;
  b.fast = hybrid.render_view(camera, pose, &b.stats);
  b.ref = field::render_view(model, camera, pose);
  return b;
}

TEST(HybridRenderer, AgreesWithFieldMarchingOnTheSphere) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const SphereFixture& f = sphere();
  const field::RenderModel& model = *f.trained_view;
  // The 150-step model's occupancy grid is still in warm-up (every cell occupied), so the front
  // check would send every ray to the fallback; it is tested on its own below.
  HybridRenderOptions options;
  options.check_front = false;
  const HybridRenderer hybrid(model, f.mesh_world, options);
  std::vector<double> rel_depth;
  double psnr_gap_max = 0.0;
  HybridStats total;
  for (int v : {0, 5}) {
    const auto [fast, ref, stats] = render_both(hybrid, model, f, v);
    total.rays += stats.rays, total.mesh_rays += stats.mesh_rays;
    for (size_t i = 0; i < ref.depth_z.data.size(); ++i) {
      const float a = ref.depth_z.data[i], b = fast.depth_z.data[i];
      if (std::isfinite(a) && std::isfinite(b)) rel_depth.push_back(std::abs(a - b) / a);
      else EXPECT_EQ(std::isfinite(a), std::isfinite(b)) << "pixel " << i;
    }
    const double gt_ref = field::psnr(ref.rgb, f.scene.scene.images[static_cast<size_t>(v)]);
    const double gt_fast = field::psnr(fast.rgb, f.scene.scene.images[static_cast<size_t>(v)]);
    psnr_gap_max = std::max(psnr_gap_max, std::abs(gt_ref - gt_fast));
  }
  ASSERT_GT(rel_depth.size(), 500u);  // the sphere covers ~1/4 of 2 x 48 x 36 pixels
  // 0.5%: the target; the two paths differ only by where the samples start.
  EXPECT_LE(median(rel_depth), 0.005);
  // 2.5 dB, not the 0.3 dB: with check_front off the fast path skips the haze this
  // 150-step field still has in front of the sphere (measured gap 1.8 dB); the default
  // (check_front on) sends those rays to the reference path (next tests). A wrong frame or a
  // hit at the wrong depth costs > 5 dB.
  EXPECT_LE(psnr_gap_max, 2.5);
  // The fast path must be taken on a fair share of the sphere's pixels (~1/3 of the image;
  // measured 10% of all rays: the rest miss the mesh or fail the band test).
  EXPECT_GT(static_cast<double>(total.mesh_rays), 0.05 * static_cast<double>(total.rays));
}

// Mean absolute 8-bit colour difference per channel, in [0, 1].
double mean_colour_difference(const Image8& a, const Image8& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(static_cast<double>(a.rgb[i]) - static_cast<double>(b.rgb[i]));
  return sum / (255.0 * static_cast<double>(a.rgb.size()));
}

TEST(HybridRenderer, AgreesWithFieldMarchingOnAPrunedGridWithTheFrontCheck) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const SphereFixture& f = sphere();
  const field::RenderModel& model = *f.pruned_view;
  ASSERT_LT(model.occupancy().occupied_count(), model.occupancy().n_cells());  // the update pruned the grid
  const HybridRenderer hybrid(model, f.mesh_world);  // default options: the contract as shipped
  std::vector<double> rel_depth;
  HybridStats total;
  for (int v : {1, 7}) {
    const auto [fast, ref, stats] = render_both(hybrid, model, f, v);
    total.rays += stats.rays, total.mesh_rays += stats.mesh_rays;
    size_t surface_mismatch = 0;
    for (size_t i = 0; i < ref.depth_z.data.size(); ++i) {
      const float a = ref.depth_z.data[i], b = fast.depth_z.data[i];
      if (std::isfinite(a) && std::isfinite(b)) rel_depth.push_back(std::abs(a - b) / a);
      else surface_mismatch += std::isfinite(a) != std::isfinite(b);
    }
    // A pixel may cross opacity 0.5 in one path only where its opacity is ~0.5 (silhouette
    // pixels): 1% of the image (17 of 1728 pixels) allows for the sphere's outline.
    EXPECT_LE(surface_mismatch, ref.depth_z.data.size() / 100) << "view " << v;
    // 45 dB / 0.002: the fast path differs from the reference by its sample lattice and the
    // tail's coarser quadrature only (measured 72-74 dB, 1e-5); skipping a surface or taking a
    // wrong one costs > 10 levels of 255 on the sphere's pixels (< 30 dB).
    EXPECT_GT(field::psnr(fast.rgb, ref.rgb), 45.0) << "view " << v;
    EXPECT_LT(mean_colour_difference(fast.rgb, ref.rgb), 0.002) << "view " << v;
  }
  ASSERT_GT(rel_depth.size(), 250u);  // the sphere covers ~1/4 of 2 x 48 x 36 pixels
  // 0.5%: the target; the paths differ only by where the samples start.
  EXPECT_LE(median(rel_depth), 0.005);
  // With a pruned grid the front check must still let rays through: measured 35 of 3456 (1%;
  // this short training meshes only part of the sphere, most rays miss the mesh and the grid
  // keeps haze in front of the rest). Zero would mean the check rejects every ray.
  EXPECT_GT(total.mesh_rays, 10);
}

TEST(HybridRenderer, RaysMissingTheMeshFallBackToFieldMarching) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const SphereFixture& f = sphere();
  const field::RenderModel& model = *f.trained_view;
  HybridRenderOptions options;
  options.tail_step_scale = 1;  // the fallback's tail on the reference lattice: exactly the reference
  const HybridRenderer hybrid(model, f.mesh_world, options);
  // From the origin of the working frame's box outward: first from outside the sphere, away from it.
  const Eigen::Vector3f centre_work = (model.work_from_world() * Eigen::Vector3d::Zero()).cast<float>();
  std::vector<Ray> rays;
  for (int i = 0; i < 64; ++i) {
    const float a = 0.1f * static_cast<float>(i);
    Ray r;
    r.dir = Eigen::Vector3f(std::cos(a), 0.3f, std::sin(a)).normalized();
    r.origin = centre_work + 0.8f * r.dir;  // beyond the sphere (radius ~0.5 x scale), looking out
    rays.push_back(r);
  }
  std::vector<field::RenderedRay> fast, ref;
  HybridStats stats;
  hybrid.render_rays(rays, fast, &stats);
  field::render_rays(model, rays, ref);
  EXPECT_EQ(stats.fallback_miss, 64);
  for (size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(fast[i].rgb, ref[i].rgb);  // exactly the reference path
    EXPECT_EQ(fast[i].opacity, ref[i].opacity);
  }
}

TEST(HybridRenderer, AMeshSurfaceTheFieldDoesNotHaveFallsBack) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const SphereFixture& f = sphere();
  const field::RenderModel& model = *f.trained_view;
  // A fake wall between a camera and the sphere, where the field is empty: 0.3 in front of the
  // camera (the 150-step fixture, trained without occupancy pruning, has density >= 0.5
  // opacity a band deep at 0.4-0.6 in front of the camera on ~1% of the rays with the bf16
  // MLP training, on none with fp32).
  constexpr float kWallZ = 0.3f;
  const Rigid3d& pose = f.scene.scene.views[0].cam_from_world;
  const Rigid3d world_from_cam = pose.inverse();
  TriangleMesh wall;
  for (const auto& xy : {Eigen::Vector2d(-2, -2), Eigen::Vector2d(2, -2), Eigen::Vector2d(2, 2), Eigen::Vector2d(-2, 2)})
    wall.vertices.push_back((world_from_cam * Eigen::Vector3d(xy.x(), xy.y(), kWallZ)).cast<float>());
  wall.triangles = {{0, 1, 2}, {0, 2, 3}};
  HybridRenderOptions options;
  options.check_front = false;  // only the band test can catch it
  options.tail_step_scale = 1;  // the fallback's tail on the reference lattice: exactly the reference
  const HybridRenderer hybrid(model, wall, options);
  const auto [fast, ref, stats] = render_both(hybrid, model, f, 0);
  // The premise: the field puts no ray's midpoint near the wall (every reference depth lies
  // beyond 1.5x the wall's: less than half of any ray's weight is by the wall's band; the
  // nearest is 0.51 with the bf16-trained fixture).
  EXPECT_GT(*std::min_element(ref.depth_z.data.begin(), ref.depth_z.data.end()), 1.5f * kWallZ);
  EXPECT_EQ(stats.mesh_rays, 0);
  EXPECT_EQ(stats.fallback_band, stats.rays);
  EXPECT_EQ(fast.rgb.rgb, ref.rgb.rgb);
  EXPECT_EQ(fast.depth_z.data, ref.depth_z.data);
}

TEST(HybridRenderer, OccupiedCellsInFrontOfTheBandFallBack) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const SphereFixture& f = sphere();
  const field::RenderModel& model = *f.trained_view;
  ASSERT_EQ(model.occupancy().occupied_count(), model.occupancy().n_cells());  // warm-up: all occupied
  HybridRenderOptions options;  // check_front on by default
  options.tail_step_scale = 1;  // the fallback's tail on the reference lattice: exactly the reference
  const HybridRenderer hybrid(model, f.mesh_world, options);
  const auto [fast, ref, stats] = render_both(hybrid, model, f, 3);
  EXPECT_EQ(stats.mesh_rays, 0);
  EXPECT_GT(stats.fallback_front, 0);
  EXPECT_EQ(stats.fallback_front + stats.fallback_miss, stats.rays);
  EXPECT_EQ(fast.rgb.rgb, ref.rgb.rgb);
  EXPECT_EQ(fast.depth_z.data, ref.depth_z.data);
}

TEST(HybridRenderer, FallbackRaysOnTheCoarseTailKeepTheReferenceDepths) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const SphereFixture& f = sphere();
  const field::RenderModel& model = *f.trained_view;
  // Every ray falls back (warm-up grid: all cells occupied in front of the band), with the
  // default tail: once transmittance is below tail_transmittance the march goes on 8x coarser.
  const HybridRenderOptions options;
  ASSERT_GT(options.tail_step_scale, 1);
  const HybridRenderer hybrid(model, f.mesh_world, options);
  const auto [fast, ref, stats] = render_both(hybrid, model, f, 3);
  const Camera& camera = f.scene.scene.camera_of(3);
  ASSERT_EQ(stats.mesh_rays, 0);
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      // The samples before the switch are the reference's, and the cumulative weight has passed
      // 1 - tail_transmittance >= 0.9 there: t_low, t_mid and t_high are bit-identical.
      EXPECT_EQ(fast.t_low.at(u, v), ref.t_low.at(u, v));
      EXPECT_EQ(fast.t_mid.at(u, v), ref.t_mid.at(u, v));
      EXPECT_EQ(fast.t_high.at(u, v), ref.t_high.at(u, v));
      // Colour and opacity differ only by the tail's weight (< tail_transmittance) times a
      // colour difference (<= 1), plus 8-bit rounding.
      const std::uint8_t* a = fast.rgb.pixel(u, v);
      const std::uint8_t* b = ref.rgb.pixel(u, v);
      for (int c = 0; c < 3; ++c)
        EXPECT_LE(std::abs(int{a[c]} - int{b[c]}), static_cast<int>(std::ceil(255.0f * options.tail_transmittance)) + 1);
      EXPECT_NEAR(fast.opacity.at(u, v), ref.opacity.at(u, v), options.tail_transmittance);
    }
}

// Rays stream through a pool of field.tile_rays slots (a finished ray's slot takes the next ray):
// the slot count changes only which samples share a network batch, and a sample's density and
// colour do not depend on its batch, so the outputs are bit-identical. 5 slots (tasks of 80
// rays, refilled hundreds of times) against the default 256 (one task for this small view).
TEST(HybridRenderer, OutputsDoNotDependOnTheNumberOfRaySlots) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const SphereFixture& f = sphere();
  const field::RenderModel& model = *f.pruned_view;
  const HybridRenderOptions wide;
  HybridRenderOptions narrow;
  narrow.field.tile_rays = 5;
  const HybridRenderer a(model, f.mesh_world, wide), b(model, f.mesh_world, narrow);
  const Camera& camera = f.scene.scene.camera_of(2);
  const Rigid3d& pose = f.scene.scene.views[2].cam_from_world;
  HybridStats stats_a, stats_b;
  const field::RenderedView va = a.render_view(camera, pose, &stats_a);
  const field::RenderedView vb = b.render_view(camera, pose, &stats_b);
  ASSERT_GT(stats_a.mesh_rays, 0);  // both paths are exercised
  ASSERT_GT(stats_a.rays - stats_a.mesh_rays, 0);
  EXPECT_EQ(stats_a.mesh_rays, stats_b.mesh_rays);
  EXPECT_EQ(va.rgb.rgb, vb.rgb.rgb);
  EXPECT_EQ(va.depth_z.data, vb.depth_z.data);
  EXPECT_EQ(va.t_low.data, vb.t_low.data);
  EXPECT_EQ(va.t_high.data, vb.t_high.data);
  EXPECT_EQ(va.opacity.data, vb.opacity.data);
}

TEST(HybridRenderer, EmptyMeshAndBadOptionsAreClearErrors) {
  const SphereFixture& f = sphere();
  EXPECT_THROW(HybridRenderer(*f.trained_view, TriangleMesh{}), InputError);
  HybridRenderOptions options;
  options.band = 0.0f;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.min_band_opacity = 1.5f;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.tail_transmittance = 0.2f;  // t_high (weight 0.9) would be taken on the coarse lattice
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.tail_step_scale = 0;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.band_step_scale = 9;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.first_round_samples = 0;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.min_round_samples = 0;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.min_round_samples = 6;
  options.max_round_samples = 4;  // below the minimum
  EXPECT_THROW(options.check(), InputError);
}

}  // namespace
}  // namespace adf
