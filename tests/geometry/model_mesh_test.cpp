#include "adf/geometry/model_mesh.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>

#include "adf/core/error.h"
#include "adf/field/contraction.h"
#include "adf/field/trainer.h"
#include "adf/geometry/mesh_distance.h"
#include "field/analytic_scene.h"
#include "geometry/test_meshes.h"
#include "support/test_support.h"

namespace adf {
namespace {

// The analytic sphere trained briefly with a small field (as tests/field/trainer_test.cpp),
// once per test binary run of this file.
const field::Model& sphere_model(double* radius_world = nullptr) {
  static const test::AnalyticScene scene = test::make_analytic_scene(12, 48, 36);
  static const std::unique_ptr<field::Trainer> trainer = [] {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    field::FieldConfig config;
    config.n_levels = 8;
    config.log2_hashmap_size = 15;
    config.finest_resolution_base = 256.0;
    field::TrainOptions options;
    options.steps = 150;
    options.target_samples_per_step = 1 << 14;
    options.threads = 2;
    options.seed = 7;
    auto t = std::make_unique<field::Trainer>(scene.scene, config, options);
    t->train();
    return t;
  }();
  if (radius_world) *radius_world = scene.radius;
  return trainer->model();
}

TEST(ModelMesh, SphereModelGivesAMeshNearTheTrueSphere) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  double radius = 0.0;
  const field::Model& model = sphere_model(&radius);
  ModelMeshOptions options;
  options.resolution = 96;
  ExtractionStats stats;
  const TriangleMesh mesh = extract_model_mesh(model, options, {}, &stats);
  ASSERT_GT(mesh.num_triangles(), 1000u);
  ASSERT_TRUE(mesh.has_colors());
  EXPECT_GT(stats.occupied_blocks, 0);  // 150 steps leave the grid in warm-up (all occupied)
  double sum_abs = 0.0, sum_signed = 0.0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const double d = v.cast<double>().norm() - radius;  // world frame: sphere at the origin
    sum_abs += std::abs(d);
    sum_signed += d;
  }
  const double n = static_cast<double>(mesh.num_vertices());
  // 15% of the radius: this 150-step field's sphere is still small (signed mean -0.048 world
  // units, ~10%, with the default GridHash::AddX; -0.036 with Xor; the same for thresholds
  // 7..20, i.e. the field's own shrink, not the iso level); a frame mix-up (working vs world,
  // scale ~0.5) would be off by ~50% of the radius.
  EXPECT_LT(sum_abs / n, 0.15 * radius) << "signed mean " << sum_signed / n;
  for (const Eigen::Vector3f& c : mesh.colors) {
    EXPECT_GE(c.minCoeff(), 0.0f);
    EXPECT_LE(c.maxCoeff(), 1.0f);
  }
  // Vertex colours against the analytic albedo at the nearest sphere point: 0.15 mean absolute
  // error per channel (the albedo spans 0.1..0.9 with a texture period of ~0.7 world units;
  // measured 0.11 for this short training; colours of the wrong points or the environment
  // score ~0.25..0.3).
  double color_error = 0.0;
  for (size_t i = 0; i < mesh.num_vertices(); ++i) {
    const Eigen::Vector3d p = mesh.vertices[i].cast<double>().normalized() * radius;
    color_error += static_cast<double>((mesh.colors[i] - test::sphere_albedo(p)).cwiseAbs().mean());
  }
  EXPECT_LT(color_error / n, 0.15);
}

TEST(ModelMesh, WorkFrameMeshMapsToTheWorldFrameMesh) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const field::Model& model = sphere_model();
  ModelMeshOptions options;
  options.resolution = 32;
  options.colors = false;
  options.frame = MeshFrame::Work;
  const TriangleMesh work = extract_model_mesh(model, options);
  options.frame = MeshFrame::World;
  const TriangleMesh world = extract_model_mesh(model, options);
  ASSERT_EQ(work.num_vertices(), world.num_vertices());
  const TriangleMesh back = transform_mesh(world, model.work_from_world);
  for (size_t i = 0; i < work.num_vertices(); ++i)
    EXPECT_LT((back.vertices[i] - work.vertices[i]).norm(), 1e-5f);  // 1e-5: float round trip of |x| <= 1
}

TEST(ModelMesh, NothingAboveTheThresholdIsAClearError) {
  const field::Model& model = sphere_model();
  ModelMeshOptions options;
  options.resolution = 16;
  options.density_threshold = 1e9f;  // no trained density comes near this
  options.source = "my_model";
  try {
    extract_model_mesh(model, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("my_model"), std::string::npos) << e.what();
  }
}

// A room of matter beyond |x| = 3 (working frame) around a ball of radius 0.5.
void room_density(const float* xyz, int n, float* sigma) {
  for (int i = 0; i < n; ++i) {
    const float r = Eigen::Vector3f(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]).norm();
    sigma[i] = (r >= 3.0f || r <= 0.5f) ? 100.0f : 0.0f;
  }
}

TEST(ModelMesh, BackgroundSurfaceLiesOnTheWallsBeyondTheUnitBox) {
  ModelMeshOptions options;
  options.background_resolution = 128;
  const TriangleMesh mesh = extract_background_surface(room_density, {}, options);
  ASSERT_GT(mesh.num_triangles(), 1000u);
  const float cell_contracted = 2.0f * field::kContractedHalfExtent / static_cast<float>(options.background_resolution);
  float worst = 0.0f;
  for (const Eigen::Vector3f& x : mesh.vertices) {
    // A marching-cubes vertex lies on a lattice edge (one contracted cell long) that crosses
    // the step in density. Uncontracting x = u / (s (2 - s)), s = |u|_inf, stretches a
    // contracted step by m^2 = 1 / (2 - s)^2 along the dominant axis, and the cross terms
    // u_j d/ds(1 / (s (2 - s))) add at most a factor sqrt(1 + 8 ((s - 1) / s)^2); along the
    // edge s grows to at most the vertex's plus one cell (s_far).
    const float m = field::inf_norm(x);
    ASSERT_GE(m, 1.0f);  // nothing of the ball inside the unit box
    const float s_far = 2.0f - 1.0f / m + cell_contracted;
    const float m_far = 1.0f / (2.0f - s_far);
    const float cross = std::sqrt(1.0f + 8.0f * ((s_far - 1.0f) / s_far) * ((s_far - 1.0f) / s_far));
    const float err = std::abs(x.norm() - 3.0f) / (cell_contracted * m_far * m_far * cross);
    worst = std::max(worst, err);
  }
  EXPECT_LE(worst, 1.0f) << "worst vertex distance from the wall, in stretched lattice cells";
}

TEST(ModelMesh, BackgroundSurfaceOfASceneWithoutBackgroundIsEmpty) {
  ModelMeshOptions options;
  options.background_resolution = 64;
  const DensityFn ball_only = [](const float* xyz, int n, float* sigma) {
    for (int i = 0; i < n; ++i)
      sigma[i] = Eigen::Vector3f(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]).norm() <= 0.5f ? 100.0f : 0.0f;
  };
  EXPECT_TRUE(extract_background_surface(ball_only, {}, options).empty());  // not an error
  options.background_max_contracted = 2.0f;  // the cube's faces map to infinity
  EXPECT_THROW(extract_background_surface(ball_only, {}, options), InputError);
}

TEST(ModelMesh, TrianglesNoCameraSeesAreDropped) {
  const test::AnalyticScene scene = test::make_analytic_scene(12, 48, 36);
  TriangleMesh both = test::make_uv_sphere(Eigen::Vector3f::Zero(), 0.5f, 24, 48);
  const size_t outer_triangles = both.num_triangles();
  both.append(test::make_uv_sphere(Eigen::Vector3f::Zero(), 0.25f, 12, 24));  // hidden inside the outer one
  std::vector<int> camera_index;
  std::vector<Rigid3d> poses;
  for (const View& v : scene.scene.views) camera_index.push_back(v.camera_index), poses.push_back(v.cam_from_world);
  const TriangleMesh kept = keep_visible_triangles(both, scene.scene.cameras, camera_index, poses, Sim3d{});
  // Every kept vertex is on the outer sphere; the ring of 12 cameras sees most of it (not the
  // poles' caps beyond its tilt), and nothing of the inner one.
  ASSERT_GT(kept.num_triangles(), outer_triangles / 2);
  EXPECT_LE(kept.num_triangles(), outer_triangles);
  for (const Eigen::Vector3f& x : kept.vertices) EXPECT_NEAR(x.norm(), 0.5f, 1e-4f);
}

TEST(ModelMesh, BadOptionsAreClearErrors) {
  ModelMeshOptions options;
  options.resolution = 1;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.density_threshold = 0.0f;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.color_probe_distance = -1.0f;
  EXPECT_THROW(options.check(), InputError);
}

TEST(ModelMesh, ModelFolderWithoutCheckpointIsAClearError) {
  const auto dir = test::temp_dir("no_checkpoint");
  EXPECT_THROW(field::load_model(dir), InputError);
}

TEST(ModelMesh, ExtractedMeshAgainstTheGroundTruthMesh) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  double radius = 0.0;
  const field::Model& model = sphere_model(&radius);
  ModelMeshOptions options;
  options.resolution = 96;
  options.colors = false;
  const TriangleMesh mesh = extract_model_mesh(model, options);
  // The scene's true surface, tessellated finely enough (sagitta ~1e-4 of the radius) not to matter.
  const TriangleMesh truth = test::make_uv_sphere(Eigen::Vector3f::Zero(), static_cast<float>(radius), 96, 192);
  MeshComparisonOptions compare;
  compare.samples = 20000;
  compare.coverage_tolerance_share = 0.04;
  const MeshComparison c = compare_meshes(mesh, truth, compare);
  // The 150-step sphere is ~7% small (signed mean -0.036 world units, SphereModelGivesAMesh...):
  // its vertices lie ~2.1% of the extent (2 sqrt(3) 0.5 = 1.73) from the true sphere. 3.5%
  // allows for that shrink and its noise; a frame mix-up (working vs world, scale ~0.5) puts them
  // ~0.25 away, 14% of the extent.
  EXPECT_LT(c.vertices_to_true.mean, 0.035 * c.extent);
  EXPECT_LT(c.samples_to_true.mean, 0.035 * c.extent);  // the same, by area
  // Completeness is what the 150-step budget lacks: its density passes the iso level on only
  // part of the sphere (measured coverage 0.24 at 4% of the extent, 0.069; the true samples are
  // 0.11 of the extent from the mesh on average; the hybrid tests see the same: most rays miss
  // this mesh). The bounds keep that from getting worse; a mesh in the wrong frame covers none.
  EXPECT_GT(c.coverage, 0.15);
  EXPECT_LT(c.true_to_extracted.mean, 0.2 * c.extent);
}

TEST(ModelMesh, CheckpointOfAnotherVersionIsAClearError) {
  const field::Model& model = sphere_model();
  const auto dir = test::temp_dir("other_version");
  field::save_model(dir, model);
  const auto path = field::model_checkpoint_path(dir);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 12u);
  bytes[8] = 7;  // the u32 format version follows the 8-byte magic (checkpoint_file.h)
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  try {
    field::load_model(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("version 7"), std::string::npos) << what;
    EXPECT_NE(what.find("model.adf"), std::string::npos) << what;
  }
}

TEST(ModelMesh, OccupancyGridRoundTripsThroughItsFile) {
  const field::Model& model = sphere_model();
  const auto dir = test::temp_dir("occupancy");
  const auto path = occupancy_grid_path(dir);
  save_occupancy_grid(path, model.occupancy);
  int resolution = 0;
  const std::vector<std::uint8_t> bits = read_occupancy_bits(path, resolution);
  ASSERT_EQ(resolution, model.occupancy.resolution());
  ASSERT_EQ(static_cast<std::int64_t>(bits.size()), model.occupancy.n_cells());
  std::int64_t occupied = 0, mismatches = 0;
  for (std::int64_t i = 0; i < model.occupancy.n_cells(); ++i) {
    occupied += bits[static_cast<size_t>(i)];
    mismatches += (bits[static_cast<size_t>(i)] != 0) != model.occupancy.occupied(i);
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(occupied, model.occupancy.occupied_count());
  EXPECT_THROW(read_occupancy_bits(dir / "absent.bin", resolution), InputError);
}

}  // namespace
}  // namespace adf
