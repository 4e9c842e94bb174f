#include "adf/geometry/mesh_extraction.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "adf/core/error.h"

namespace adf {
namespace {

struct Ball {
  Eigen::Vector3f center;
  float radius;
};

// sigma = 100 inside, 0 far outside, 50 exactly on each sphere, with a smooth tanh falloff of
// width `falloff` (the union of the balls takes the densest).
DensityFn balls_density(std::vector<Ball> balls, float falloff, std::atomic<std::int64_t>* evaluations = nullptr) {
  return [balls = std::move(balls), falloff, evaluations](const float* xyz, int n, float* sigma) {
    if (evaluations) *evaluations += n;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3f p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      float best = 0.0f;
      for (const Ball& b : balls)
        best = std::max(best, 50.0f * (1.0f - std::tanh(((p - b.center).norm() - b.radius) / falloff)));
      sigma[i] = best;
    }
  };
}

bool closed_and_oriented(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) ++directed[{t[c], t[(c + 1) % 3]}];
  for (const auto& [edge, count] : directed)
    if (count != 1 || directed.count({edge.second, edge.first}) == 0) return false;
  return true;
}

double signed_volume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles)
    volume += mesh.vertices[static_cast<std::size_t>(t[0])].cast<double>().dot(
                  mesh.vertices[static_cast<std::size_t>(t[1])].cast<double>().cross(mesh.vertices[static_cast<std::size_t>(t[2])].cast<double>())) / 6.0;
  return volume;
}

double area(const TriangleMesh& mesh) {
  double total = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(t[0])].cast<double>();
    total += 0.5 * (mesh.vertices[static_cast<std::size_t>(t[1])].cast<double>() - a)
                       .cross(mesh.vertices[static_cast<std::size_t>(t[2])].cast<double>() - a).norm();
  }
  return total;
}

ExtractionOptions options_at(int resolution) {
  ExtractionOptions options;
  options.resolution = resolution;
  options.density_threshold = 50.0f;  // exactly on the spheres of balls_density
  options.source = "test.model";
  return options;
}

const Eigen::Vector3f kBoxMin(-1.0f, -1.0f, -0.5f), kBoxMax(1.0f, 1.0f, 0.5f);

TEST(MeshExtraction, SphereIsClosedAccurateAndOutward) {
  const Ball ball{{0.1f, -0.05f, 0.02f}, 0.4f};
  const int resolution = 96;
  const float cell = 2.0f / static_cast<float>(resolution);
  ExtractionStats stats;
  const TriangleMesh mesh = extract_mesh(balls_density({ball}, 2.0f * cell), kBoxMin, kBoxMax, options_at(resolution), {}, &stats);
  EXPECT_EQ(stats.num_samples, Eigen::Vector3i(97, 97, 49));  // 1 x 1 x 0.5 box: 96 x 96 x 48 cells
  ASSERT_TRUE(closed_and_oriented(mesh));
  const int euler = static_cast<int>(mesh.num_vertices()) - static_cast<int>(3 * mesh.num_triangles() / 2) +
                    static_cast<int>(mesh.num_triangles());
  EXPECT_EQ(euler, 2);
  for (const Eigen::Vector3f& v : mesh.vertices)
    // Half a cell: the vertex is the linear interpolation of a tanh profile 2 cells wide, which
    // is nearly linear across one cell about its centre (the measured error is far smaller).
    EXPECT_LT(std::abs((v - ball.center).norm() - ball.radius), 0.5f * cell);
  const double pi = std::numbers::pi, r = ball.radius;
  // 2%: a polyhedron through points of the sphere at 19 cells per radius.
  EXPECT_NEAR(area(mesh), 4.0 * pi * r * r, 0.02 * 4.0 * pi * r * r);
  EXPECT_NEAR(signed_volume(mesh), 4.0 / 3.0 * pi * r * r * r, 0.02 * 4.0 / 3.0 * pi * r * r * r);
  EXPECT_EQ(stats.final_faces, mesh.num_triangles());
  EXPECT_EQ(stats.density_evaluations, std::int64_t{97} * 97 * 49);
}

const std::vector<Ball> kTwoBallsAndFloater = {
    {{-0.45f, 0.0f, 0.0f}, 0.4f}, {{0.5f, 0.1f, 0.0f}, 0.25f}, {{0.5f, -0.7f, 0.2f}, 0.04f}};

TEST(MeshExtraction, CleanupDropsTheFloaterAndDecimationMeetsTheTarget) {
  const int resolution = 80;
  const float cell = 2.0f / static_cast<float>(resolution);
  const DensityFn density = balls_density(kTwoBallsAndFloater, 1.5f * cell);
  ExtractionStats stats;
  const TriangleMesh mesh = extract_mesh(density, kBoxMin, kBoxMax, options_at(resolution), {}, &stats);
  EXPECT_EQ(stats.components_removed, 1u);
  EXPECT_GT(stats.faces_removed_with_components, 0u);
  EXPECT_TRUE(closed_and_oriented(mesh));
  std::size_t near_big = 0, near_medium = 0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    EXPECT_GT((v - kTwoBallsAndFloater[2].center).norm(), 0.1f);  // the floater is gone
    near_big += (v - kTwoBallsAndFloater[0].center).norm() < 0.5f;
    near_medium += (v - kTwoBallsAndFloater[1].center).norm() < 0.35f;
  }
  EXPECT_GT(near_big, 0u);
  EXPECT_GT(near_medium, 0u);
  EXPECT_EQ(near_big + near_medium, mesh.num_vertices());

  ExtractionOptions decimating = options_at(resolution);
  decimating.target_faces = mesh.num_triangles() / 5;
  const TriangleMesh decimated = extract_mesh(density, kBoxMin, kBoxMax, decimating);
  // A collapse removes two faces of a closed mesh: the target is met exactly or missed by one.
  EXPECT_LE(decimated.num_triangles(), decimating.target_faces);
  EXPECT_GE(decimated.num_triangles() + 2, decimating.target_faces);
  EXPECT_TRUE(closed_and_oriented(decimated));
  for (const Eigen::Vector3i& t : decimated.triangles) {
    const Eigen::Vector3f centroid = (decimated.vertices[static_cast<std::size_t>(t[0])] + decimated.vertices[static_cast<std::size_t>(t[1])] +
                                      decimated.vertices[static_cast<std::size_t>(t[2])]) / 3.0f;
    float distance = std::numeric_limits<float>::infinity();
    for (int b = 0; b < 2; ++b)
      distance = std::min(distance, std::abs((centroid - kTwoBallsAndFloater[static_cast<std::size_t>(b)].center).norm() -
                                             kTwoBallsAndFloater[static_cast<std::size_t>(b)].radius));
    // One cell: 5x fewer faces means edges ~2.2x longer; their sag on the smaller sphere
    // (10 cells radius) is ~ (2.2 cells)^2 / (8 r) ~ 0.06 cell, well inside one cell.
    EXPECT_LT(distance, cell);
  }
}

TEST(MeshExtraction, OccupancyRestrictionGivesTheSameMeshWithFewerEvaluations) {
  const int resolution = 96;
  const float cell = 2.0f / static_cast<float>(resolution);
  const std::vector<Ball> balls = {{{-0.3f, 0.2f, 0.0f}, 0.2f}, {{0.4f, -0.3f, 0.1f}, 0.15f}};
  std::atomic<std::int64_t> full_count{0}, restricted_count{0};
  const TriangleMesh full = extract_mesh(balls_density(balls, 1.5f * cell, &full_count), kBoxMin, kBoxMax, options_at(resolution));

  // Conservative: sigma exceeds the threshold (50) only inside the balls, so a block is
  // occupied when it comes within one cell of a ball (the cell: margin for float rounding).
  ExtractionCallbacks callbacks;
  std::atomic<int> occupancy_calls{0};
  callbacks.occupied = [&](const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    ++occupancy_calls;
    for (const Ball& b : balls) {
      const Eigen::Vector3f nearest = b.center.cwiseMax(lo).cwiseMin(hi);
      if ((nearest - b.center).norm() < b.radius + cell) return true;
    }
    return false;
  };
  ExtractionStats stats;
  const TriangleMesh restricted =
      extract_mesh(balls_density(balls, 1.5f * cell, &restricted_count), kBoxMin, kBoxMax, options_at(resolution), callbacks, &stats);
  EXPECT_EQ(occupancy_calls.load(), 12 * 12 * 6);  // 96 x 96 x 48 cells in blocks of 8^3
  EXPECT_EQ(stats.total_blocks, 12 * 12 * 6);
  EXPECT_EQ(stats.density_evaluations, restricted_count.load());
  ASSERT_EQ(restricted.vertices, full.vertices);  // bitwise: the same samples around the surface
  ASSERT_EQ(restricted.triangles, full.triangles);
  // 1/5: the balls fill 1% of the box; even the 8-cell blocks they touch hold a small part of it.
  EXPECT_LT(restricted_count.load() * 5, full_count.load()) << restricted_count.load() << " of " << full_count.load();
}

TEST(MeshExtraction, EmptyOrFullFieldIsAClearError) {
  const DensityFn nothing = [](const float*, int n, float* sigma) { std::fill(sigma, sigma + n, 1.0f); };
  try {
    extract_mesh(nothing, kBoxMin, kBoxMax, options_at(16));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "test.model: nothing above density threshold 50 in the box [-1, 1] x [-1, 1] x [-0.5, 0.5]: "
              "the field is empty there (lower --threshold?)");
  }
  const DensityFn everything = [](const float*, int n, float* sigma) { std::fill(sigma, sigma + n, 100.0f); };
  try {
    extract_mesh(everything, kBoxMin, kBoxMax, options_at(16));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("there is no surface (raise --threshold?)"), std::string::npos) << e.what();
  }
  // Occupancy that rules out every block also leaves nothing.
  ExtractionCallbacks callbacks;
  callbacks.occupied = [](const Eigen::Vector3f&, const Eigen::Vector3f&) { return false; };
  EXPECT_THROW(extract_mesh(everything, kBoxMin, kBoxMax, options_at(16), callbacks), InputError);
}

TEST(MeshExtraction, BadInputsAreInputErrors) {
  const DensityFn density = balls_density({{{0, 0, 0}, 0.3f}}, 0.05f);
  EXPECT_THROW(extract_mesh(density, kBoxMax, kBoxMin, options_at(16)), InputError);  // inverted box
  ExtractionOptions bad = options_at(16);
  bad.density_threshold = 0.0f;
  EXPECT_THROW(extract_mesh(density, kBoxMin, kBoxMax, bad), InputError);
  bad = options_at(1);
  EXPECT_THROW(bad.check(), InputError);
  const DensityFn nan = [](const float*, int n, float* sigma) {
    std::fill(sigma, sigma + n, std::numeric_limits<float>::quiet_NaN());
  };
  try {
    extract_mesh(nan, kBoxMin, kBoxMax, options_at(16));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.model: density at ("), std::string::npos) << e.what();
  }
}

TEST(MeshExtraction, ColoursAndProgress) {
  const DensityFn density = balls_density({{{0, 0, 0}, 0.3f}}, 0.05f);
  ExtractionCallbacks callbacks;
  callbacks.vertex_color = [](const float* xyz, int n, float* rgb) {
    for (int i = 0; i < 3 * n; ++i) rgb[i] = xyz[i] + 0.5f;  // in [0.2, 0.8] on the sphere
  };
  std::vector<std::pair<std::string, double>> reports;
  callbacks.progress = [&](std::string_view stage, double fraction) { reports.emplace_back(stage, fraction); };
  ExtractionOptions options = options_at(32);
  options.batch_size = 100;  // several colour and density batches
  const TriangleMesh mesh = extract_mesh(density, kBoxMin, kBoxMax, options, callbacks);
  ASSERT_TRUE(mesh.has_colors());
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v)
    EXPECT_EQ(mesh.colors[v], (mesh.vertices[v] + Eigen::Vector3f::Constant(0.5f)).eval());
  ASSERT_FALSE(reports.empty());
  EXPECT_EQ(reports.front().first, "density");
  EXPECT_EQ(reports.back(), (std::pair<std::string, double>{"color", 1.0}));
  double last_density = 0.0;
  for (const auto& [stage, fraction] : reports)
    if (stage == "density") {
      EXPECT_GT(fraction, last_density);
      last_density = fraction;
    }
  EXPECT_EQ(last_density, 1.0);
}

}  // namespace
}  // namespace adf
