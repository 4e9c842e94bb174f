// Point-to-mesh distances through a CGAL AABB tree (kept out of every other translation unit:
// the AABB headers are slow to compile).
#include "adf/geometry/mesh_distance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/core/random.h"

namespace adf {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

constexpr const char* kOptionsName = "mesh comparison options";

Point to_point(const Eigen::Vector3f& p) {
  return Point(static_cast<double>(p.x()), static_cast<double>(p.y()), static_cast<double>(p.z()));
}

double triangle_area(const TriangleMesh& mesh, const Eigen::Vector3i& t) {
  const Eigen::Vector3d a = mesh.vertices[static_cast<size_t>(t[0])].cast<double>();
  const Eigen::Vector3d b = mesh.vertices[static_cast<size_t>(t[1])].cast<double>();
  const Eigen::Vector3d c = mesh.vertices[static_cast<size_t>(t[2])].cast<double>();
  return 0.5 * (b - a).cross(c - a).norm();
}

}  // namespace

std::vector<Eigen::Vector3f> sample_surface(const TriangleMesh& mesh, int count, std::uint32_t seed) {
  mesh.check_valid();
  std::vector<double> cumulative(mesh.num_triangles());
  double total = 0.0;
  for (size_t i = 0; i < mesh.num_triangles(); ++i) {
    total += triangle_area(mesh, mesh.triangles[i]);
    cumulative[i] = total;
  }
  std::vector<Eigen::Vector3f> points;
  if (!(total > 0.0) || count <= 0) return points;
  points.reserve(static_cast<size_t>(count));
  Pcg32 rng(seed);
  for (int k = 0; k < count; ++k) {
    const double pick = rng.next_double() * total;
    const size_t i = std::min(static_cast<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) -
                                                  cumulative.begin()),
                              cumulative.size() - 1);
    const Eigen::Vector3i& t = mesh.triangles[i];
    // Uniform barycentrics by the square-root map (Osada et al.).
    const double r1 = std::sqrt(rng.next_double()), r2 = rng.next_double();
    const Eigen::Vector3d a = mesh.vertices[static_cast<size_t>(t[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[static_cast<size_t>(t[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[static_cast<size_t>(t[2])].cast<double>();
    points.push_back(((1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c).cast<float>());
  }
  return points;
}

struct MeshDistance::Impl {
  std::vector<Triangle> triangles;
  Tree tree;
};

MeshDistance::MeshDistance(const TriangleMesh& target) : impl_(std::make_unique<Impl>()) {
  target.check_valid();
  for (const Eigen::Vector3i& t : target.triangles) {
    if (!(triangle_area(target, t) > 0.0)) continue;
    impl_->triangles.emplace_back(to_point(target.vertices[static_cast<size_t>(t[0])]),
                                  to_point(target.vertices[static_cast<size_t>(t[1])]),
                                  to_point(target.vertices[static_cast<size_t>(t[2])]));
  }
  if (impl_->triangles.empty()) throw_input_error("mesh distance", "target", "expected a mesh with triangles of non-zero area");
  impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
  impl_->tree.build();
  // Builds the search structure for the first query now, so const queries from many threads
  // only read the tree.
  impl_->tree.accelerate_distance_queries();
}

MeshDistance::~MeshDistance() = default;
MeshDistance::MeshDistance(MeshDistance&&) noexcept = default;
MeshDistance& MeshDistance::operator=(MeshDistance&&) noexcept = default;

double MeshDistance::distance(const Eigen::Vector3f& point) const {
  return std::sqrt(impl_->tree.squared_distance(to_point(point)));
}

std::vector<double> MeshDistance::distances(std::span<const Eigen::Vector3f> points) const {
  std::vector<double> out(points.size());
  parallel_for(0, static_cast<std::int64_t>(points.size()), 256,
               [&](std::int64_t i) { out[static_cast<size_t>(i)] = distance(points[static_cast<size_t>(i)]); });
  return out;
}

DistanceSummary summarize_distances(std::vector<double> values) {
  DistanceSummary s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  double sum = 0.0;
  for (const double v : values) sum += v;
  const auto rank = [&](double q) { return values[static_cast<size_t>(std::lround(q * static_cast<double>(n - 1)))]; };
  s.count = static_cast<std::int64_t>(n);
  s.mean = sum / static_cast<double>(n);
  s.median = rank(0.5);
  s.p90 = rank(0.9);
  s.max = values.back();
  return s;
}

void MeshComparisonOptions::check() const {
  if (samples < 1) throw_input_error(kOptionsName, "samples", "expected >= 1");
  if (!(coverage_tolerance_share > 0.0) || !std::isfinite(coverage_tolerance_share))
    throw_input_error(kOptionsName, "coverage_tolerance_share", "expected a finite share > 0");
}

MeshComparison compare_meshes(const TriangleMesh& extracted, const TriangleMesh& truth,
                              const MeshComparisonOptions& options) {
  options.check();
  const auto keep = [&](std::vector<Eigen::Vector3f> points) {
    if (options.region.isEmpty()) return points;
    std::erase_if(points, [&](const Eigen::Vector3f& p) { return !options.region.contains(p); });
    return points;
  };
  const std::vector<Eigen::Vector3f> true_samples = keep(sample_surface(truth, options.samples, options.seed));
  if (true_samples.empty()) throw_input_error("mesh comparison", "truth", "expected true surface inside the region");
  const std::vector<Eigen::Vector3f> extracted_samples =
      keep(sample_surface(extracted, options.samples, options.seed + 1));
  const std::vector<Eigen::Vector3f> extracted_vertices = keep(extracted.vertices);
  if (extracted_samples.empty())
    throw_input_error("mesh comparison", "extracted", "expected extracted surface inside the region");

  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3f& p : true_samples) box.extend(p);
  MeshComparison c;
  c.extent = static_cast<double>(box.diagonal().norm());
  c.coverage_tolerance = options.coverage_tolerance_share * c.extent;

  const MeshDistance to_truth(truth);
  const MeshDistance to_extracted(extracted);
  c.vertices_to_true = summarize_distances(to_truth.distances(extracted_vertices));
  c.samples_to_true = summarize_distances(to_truth.distances(extracted_samples));
  const std::vector<double> completeness = to_extracted.distances(true_samples);
  const auto covered = std::count_if(completeness.begin(), completeness.end(),
                                     [&](double d) { return d <= c.coverage_tolerance; });
  c.coverage = static_cast<double>(covered) / static_cast<double>(completeness.size());
  c.true_to_extracted = summarize_distances(completeness);
  return c;
}

}  // namespace adf
