// Accuracy and completeness of an extracted mesh against the true surface (Chamfer both ways).
//
//   adf_mesh_bench MESH TRUE_MESH [--model MODEL] [--samples N] [--tolerance SHARE] [--seed S]
//
// Both meshes in the same frame (adf extract writes the input world frame, as adf synth writes
// its mesh.ply). With --model, only what extraction can produce is scored: the model's meshed
// region, the working box [-1,1]^3 (model_mesh.h), mapped to the world frame (the
// normalisation has no rotation, so the box stays axis-aligned). Figures are printed in mesh
// units and as shares of the scene extent (the bounding-box diagonal of the scored true surface).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "adf/core/error.h"
#include "adf/field/model.h"
#include "adf/geometry/mesh_distance.h"
#include "adf/geometry/mesh_io.h"

namespace {

struct Args {
  std::string mesh, truth, model;
  adf::MeshComparisonOptions options;
};

void print_summary(const char* what, const adf::DistanceSummary& s, double extent) {
  std::printf("  %-34s mean %.5f (%.3f%% of extent), median %.5f, p90 %.5f, max %.5f over %lld points\n", what, s.mean,
              100.0 * s.mean / extent, s.median, s.p90, s.max, static_cast<long long>(s.count));
}

int run(Args args) {
  const adf::TriangleMesh mesh = adf::read_mesh(args.mesh);
  const adf::TriangleMesh truth = adf::read_mesh(args.truth);
  if (!args.model.empty()) {
    const adf::field::Model model = adf::field::load_model(args.model);
    const adf::Sim3d world_from_work = model.work_from_world.inverse();
    for (const float s : {-1.0f, 1.0f})
      args.options.region.extend((world_from_work * Eigen::Vector3d::Constant(static_cast<double>(s))).cast<float>());
  }
  const adf::MeshComparison c = adf::compare_meshes(mesh, truth, args.options);
  std::printf("adf_mesh_bench: %s (%zu vertices, %zu triangles) against %s (%zu triangles)\n", args.mesh.c_str(),
              mesh.num_vertices(), mesh.num_triangles(), args.truth.c_str(), truth.num_triangles());
  if (!args.options.region.isEmpty()) {
    const Eigen::Vector3f lo = args.options.region.min(), hi = args.options.region.max();
    std::printf("  region [%.3f %.3f %.3f] - [%.3f %.3f %.3f]\n", static_cast<double>(lo.x()), static_cast<double>(lo.y()),
                static_cast<double>(lo.z()), static_cast<double>(hi.x()), static_cast<double>(hi.y()),
                static_cast<double>(hi.z()));
  }
  std::printf("  scene extent %.4f\n", c.extent);
  print_summary("extracted vertices -> true surface", c.vertices_to_true, c.extent);
  print_summary("extracted samples -> true surface", c.samples_to_true, c.extent);
  print_summary("true samples -> extracted surface", c.true_to_extracted, c.extent);
  std::printf("  coverage of the true surface within %.5f (%.2f%% of extent): %.2f%%\n", c.coverage_tolerance,
              100.0 * args.options.coverage_tolerance_share, 100.0 * c.coverage);
  std::printf("  two-way Chamfer distance %.5f (%.3f%% of extent)\n", c.chamfer(), 100.0 * c.chamfer() / c.extent);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{"Accuracy and completeness of an extracted mesh against the true surface (Chamfer both ways)"};
  app.add_option("MESH", args.mesh, "extracted mesh (adf extract: MODEL/mesh.ply)")->required();
  app.add_option("TRUE_MESH", args.truth, "true surface in the same frame (adf synth: SCENE/mesh.ply)")->required();
  app.add_option("--model", args.model, "score only the model's meshed region (its working box [-1,1]^3)");
  app.add_option("--samples", args.options.samples, "points sampled on each mesh")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  app.add_option("--tolerance", args.options.coverage_tolerance_share, "coverage tolerance, share of the extent")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", args.options.seed, "sampling seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return run(args);
  } catch (const adf::InputError& e) {
    std::fprintf(stderr, "adf_mesh_bench: error: %s\n", e.what());
    return 2;
  }
}
