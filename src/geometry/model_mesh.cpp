#include "adf/geometry/model_mesh.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <span>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/core/rays.h"
#include "adf/geometry/embree_scene.h"
#include "adf/field/contraction.h"
#include "adf/field/field_renderer.h"
#include "adf/geometry/mesh_io.h"

namespace adf {
namespace {

constexpr const char* kOptionsName = "model mesh options";
constexpr const char* kOccupancyFormat = "adf-occupancy";
constexpr int kOccupancyVersion = 1;

// True when an occupancy cell overlapping the closed contracted-cube box [lo, hi] is occupied
// (inside the identity region [-1,1]^3 contracted == working coordinates).
bool any_cell_occupied(const field::OccupancyGrid& grid, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const Eigen::Vector3i c0 = grid.cell_of_contracted(lo), c1 = grid.cell_of_contracted(hi);
  for (int x = c0.x(); x <= c1.x(); ++x)
    for (int y = c0.y(); y <= c1.y(); ++y)
      for (int z = c0.z(); z <= c1.z(); ++z)
        if (grid.occupied(Eigen::Vector3i(x, y, z))) return true;
  return false;
}

// The triangles of `mesh` for which keep(triangle) holds, with only the vertices (and colours)
// they use, in their original order of first use.
template <typename KeepFn>
TriangleMesh keep_triangles(const TriangleMesh& mesh, const KeepFn& keep) {
  TriangleMesh out;
  std::vector<int> remap(mesh.num_vertices(), -1);
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    if (!keep(tri)) continue;
    Eigen::Vector3i o;
    for (int k = 0; k < 3; ++k) {
      int& v = remap[static_cast<size_t>(tri[k])];
      if (v < 0) {
        v = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[static_cast<size_t>(tri[k])]);
        if (mesh.has_colors()) out.colors.push_back(mesh.colors[static_cast<size_t>(tri[k])]);
      }
      o[k] = v;
    }
    out.triangles.push_back(o);
  }
  return out;
}

// Area-weighted vertex normals (unit; zero for isolated vertices).
std::vector<Eigen::Vector3f> vertex_normals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> n(mesh.num_vertices(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Eigen::Vector3f& b = mesh.vertices[static_cast<size_t>(t[1])];
    const Eigen::Vector3f& c = mesh.vertices[static_cast<size_t>(t[2])];
    const Eigen::Vector3f area_normal = (b - a).cross(c - a);  // length = 2 x area
    for (int k = 0; k < 3; ++k) n[static_cast<size_t>(t[k])] += area_normal;
  }
  for (Eigen::Vector3f& v : n) {
    const float len = v.norm();
    v = len > 0.0f ? Eigen::Vector3f(v / len) : Eigen::Vector3f::Zero();
  }
  return n;
}

// Colours of the working-frame mesh's vertices: the field rendered along -normal from
// probe_distance outside each vertex.
void color_vertices(const field::Model& model, float probe_distance, TriangleMesh& mesh,
                    const ExtractionProgressFn& progress) {
  const std::vector<Eigen::Vector3f> normals = vertex_normals(mesh);
  const size_t n = mesh.num_vertices();
  std::vector<Ray> rays(n);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3f normal = normals[i];
    if (normal.squaredNorm() == 0.0f) normal = Eigen::Vector3f::UnitZ();
    // The marcher starts at t_near: step back by it too so the probe starts probe_distance out.
    const float back = probe_distance + model.march.t_near;
    rays[i].origin = mesh.vertices[i] + back * normal;
    rays[i].dir = -normal;
  }
  mesh.colors.assign(n, Eigen::Vector3f::Zero());
  const size_t chunk = 1 << 16;
  std::vector<Ray> part;
  std::vector<field::RenderedRay> out;
  const field::RenderModel render = field::RenderModel::borrow(model);
  for (size_t b = 0; b < n; b += chunk) {
    const size_t e = std::min(n, b + chunk);
    part.assign(rays.begin() + static_cast<std::ptrdiff_t>(b), rays.begin() + static_cast<std::ptrdiff_t>(e));
    field::render_rays(render, part, out);
    for (size_t i = b; i < e; ++i) mesh.colors[i] = out[i - b].rgb.cwiseMax(0.0f).cwiseMin(1.0f);
    if (progress) progress("color", static_cast<double>(e) / static_cast<double>(n));
  }
}

}  // namespace

void ModelMeshOptions::check() const {
  if (resolution < 2 || resolution > 2048)
    throw_input_error(kOptionsName, "resolution", "expected 2..2048 cells, got " + std::to_string(resolution));
  if (!(density_threshold > 0.0f) || !std::isfinite(density_threshold))
    throw_input_error(kOptionsName, "density_threshold", "expected a finite sigma > 0 (1 / working units)");
  if (!(min_component_fraction >= 0.0 && min_component_fraction <= 1.0))
    throw_input_error(kOptionsName, "min_component_fraction", "expected a fraction in [0, 1]");
  if (background_resolution != 0 && (background_resolution < 2 || background_resolution > 2048))
    throw_input_error(kOptionsName, "background_resolution",
                      "expected 2..2048 cells, got " + std::to_string(background_resolution));
  if (!(background_max_contracted > 1.0f && background_max_contracted < 2.0f))
    throw_input_error(kOptionsName, "background_max_contracted", "expected a value in (1, 2)");
  if (!(color_probe_distance > 0.0f) || !std::isfinite(color_probe_distance))
    throw_input_error(kOptionsName, "color_probe_distance", "expected a finite distance > 0 (working units)");
}

TriangleMesh keep_visible_triangles(const TriangleMesh& mesh_work, const std::vector<Camera>& cameras,
                                    const std::vector<int>& camera_index, const std::vector<Rigid3d>& poses,
                                    const Sim3d& work_from_world) {
  ADF_CHECK(camera_index.size() == poses.size(), "keep_visible_triangles: one camera index per pose");
  if (mesh_work.empty()) return mesh_work;
  const EmbreeScene scene(mesh_work);
  std::vector<std::uint8_t> seen(mesh_work.num_triangles(), 0);
  for (size_t i = 0; i < poses.size(); ++i) {
    const Camera& camera = cameras[static_cast<size_t>(camera_index[i])];
    const RayGenerator gen(camera, poses[i], work_from_world);
    // Rows in parallel; a triangle seen by two rows is written 1 twice (a benign byte store).
    parallel_for(0, camera.height, 8, [&](std::int64_t v) {
      thread_local std::vector<MeshRay> rays;
      thread_local std::vector<Hit> hits;
      rays.resize(static_cast<size_t>(camera.width));
      hits.resize(static_cast<size_t>(camera.width));
      for (int u = 0; u < camera.width; ++u) {
        const Ray r = gen.pixel_center_ray(u, static_cast<int>(v));
        rays[static_cast<size_t>(u)] = MeshRay{r.origin, r.dir, 0.0f, std::numeric_limits<float>::infinity()};
      }
      scene.intersect(std::span<const MeshRay>(rays), std::span<Hit>(hits));
      for (const Hit& h : hits)
        if (h.hit()) std::atomic_ref<std::uint8_t>(seen[static_cast<size_t>(h.prim_id)]).store(1, std::memory_order_relaxed);
    });
  }
  std::vector<std::uint8_t> near_seen(mesh_work.num_vertices(), 0);
  for (size_t t = 0; t < seen.size(); ++t)
    if (seen[t])
      for (int k = 0; k < 3; ++k) near_seen[static_cast<size_t>(mesh_work.triangles[t][k])] = 1;
  return keep_triangles(mesh_work, [&](const Eigen::Vector3i& tri) {
    return near_seen[static_cast<size_t>(tri[0])] || near_seen[static_cast<size_t>(tri[1])] ||
           near_seen[static_cast<size_t>(tri[2])];
  });
}

TriangleMesh extract_model_mesh(const field::Model& model, const ModelMeshOptions& options,
                                const ExtractionProgressFn& progress, ExtractionStats* stats) {
  options.check();
  ExtractionOptions ex;
  ex.resolution = options.resolution;
  ex.density_threshold = options.density_threshold;
  ex.min_component_fraction = options.min_component_fraction;
  ex.target_faces = options.target_faces;
  ex.source = options.source;
  ExtractionCallbacks callbacks;
  callbacks.progress = progress;
  const field::OccupancyGrid& grid = model.occupancy;
  callbacks.occupied = [&grid](const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    return any_cell_occupied(grid, lo, hi);
  };
  const DensityFn density = [&model](const float* xyz, int n, float* sigma) { model.density_work(xyz, n, sigma); };
  TriangleMesh mesh = extract_mesh(density, Eigen::Vector3f::Constant(-1.0f), Eigen::Vector3f::Constant(1.0f), ex,
                                   callbacks, stats);
  if (options.visible_only && !model.views.empty()) {
    std::vector<int> camera_index;
    std::vector<Rigid3d> poses;
    for (const field::ModelView& v : model.views) camera_index.push_back(v.camera_index), poses.push_back(v.cam_from_world);
    mesh = keep_visible_triangles(mesh, model.cameras, camera_index, poses, model.work_from_world);
    if (mesh.empty())
      throw_input_error(options.source, "mesh", "no extracted triangle is seen by a training camera");
  }
  if (options.colors) color_vertices(model, options.color_probe_distance, mesh, progress);
  if (options.frame == MeshFrame::World) mesh = transform_mesh(mesh, model.work_from_world.inverse());
  return mesh;
}

TriangleMesh extract_background_surface(const DensityFn& density_work, const OccupancyFn& occupied_contracted,
                                        const ModelMeshOptions& options, const ExtractionProgressFn& progress) {
  options.check();
  ExtractionOptions ex;
  ex.resolution = options.background_resolution > 0 ? options.background_resolution : options.resolution;
  ex.density_threshold = options.density_threshold;
  ex.min_component_fraction = options.min_component_fraction;
  ex.source = options.source + " (background)";
  ex.allow_empty = true;
  ExtractionCallbacks callbacks;
  callbacks.occupied = occupied_contracted;
  callbacks.progress = [&progress](std::string_view stage, double fraction) {
    if (progress) progress("background " + std::string(stage), fraction);
  };
  const DensityFn density = [&density_work](const float* uvw, int n, float* sigma) {
    thread_local std::vector<float> xyz;
    xyz.resize(3 * static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3f x = field::uncontract(Eigen::Vector3f(uvw[3 * i], uvw[3 * i + 1], uvw[3 * i + 2]));
      for (int k = 0; k < 3; ++k) xyz[3 * static_cast<size_t>(i) + static_cast<size_t>(k)] = x[k];
    }
    density_work(xyz.data(), n, sigma);
  };
  const float h = field::kContractedHalfExtent;
  const TriangleMesh contracted =
      extract_mesh(density, Eigen::Vector3f::Constant(-h), Eigen::Vector3f::Constant(h), ex, callbacks);
  // Keep the shell 1 <= |u|_inf < max: the unit box has the finer foreground mesh.
  TriangleMesh mesh = keep_triangles(contracted, [&](const Eigen::Vector3i& t) {
    const Eigen::Vector3f& a = contracted.vertices[static_cast<size_t>(t[0])];
    const Eigen::Vector3f& b = contracted.vertices[static_cast<size_t>(t[1])];
    const Eigen::Vector3f& c = contracted.vertices[static_cast<size_t>(t[2])];
    const float m_centroid = field::inf_norm((a + b + c) / 3.0f);
    const float m_max = std::max({field::inf_norm(a), field::inf_norm(b), field::inf_norm(c)});
    return m_centroid >= 1.0f && m_max < options.background_max_contracted;
  });
  for (Eigen::Vector3f& v : mesh.vertices) v = field::uncontract(v);
  return mesh;
}

TriangleMesh extract_background_mesh(const field::Model& model, const ModelMeshOptions& options,
                                     const ExtractionProgressFn& progress) {
  // The occupancy grid lives in the contracted cube too: its cells are plain boxes there.
  const field::OccupancyGrid& grid = model.occupancy;
  const OccupancyFn occupied = [&grid](const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    return any_cell_occupied(grid, lo, hi);
  };
  TriangleMesh mesh = extract_background_surface(model.density_fn(), occupied, options, progress);
  if (options.frame == MeshFrame::World) mesh = transform_mesh(mesh, model.work_from_world.inverse());
  return mesh;
}

std::filesystem::path background_mesh_path(const std::filesystem::path& model_dir) {
  return model_dir / "background_mesh.ply";
}

TriangleMesh read_render_mesh(const std::filesystem::path& model_dir) {
  const std::filesystem::path surface_path = model_dir / "mesh.ply";
  if (!std::filesystem::exists(surface_path))
    throw_input_error(surface_path.string(), "mesh", "absent: run adf extract first (the hybrid renderer needs it)");
  TriangleMesh mesh = read_mesh(surface_path);
  mesh.colors.clear();
  const std::filesystem::path background_path = background_mesh_path(model_dir);
  if (std::filesystem::exists(background_path)) {
    TriangleMesh background = read_mesh(background_path);
    background.colors.clear();
    mesh.append(background);
  }
  return mesh;
}

std::shared_ptr<const EmbreeScene> make_work_scene(const field::RenderModel& model,
                                                   const TriangleMesh& mesh_world, const std::string& user) {
  if (mesh_world.empty()) throw_input_error(user, "mesh", "expected a mesh with triangles");
  return std::make_shared<const EmbreeScene>(transform_mesh(mesh_world, model.work_from_world()));
}

TriangleMesh transform_mesh(const TriangleMesh& mesh, const Sim3d& b_from_a) {
  TriangleMesh out = mesh;
  parallel_for(0, static_cast<std::int64_t>(out.vertices.size()), 4096, [&](std::int64_t i) {
    Eigen::Vector3f& v = out.vertices[static_cast<size_t>(i)];
    v = (b_from_a * v.cast<double>()).cast<float>();
  });
  return out;
}

std::filesystem::path occupancy_grid_path(const std::filesystem::path& model_dir) {
  return model_dir / "occupancy.bin";
}

void save_occupancy_grid(const std::filesystem::path& path, const field::OccupancyGrid& grid) {
  const std::int64_t n = grid.n_cells();
  std::string bits(static_cast<size_t>(n), '\0');
  for (std::int64_t i = 0; i < n; ++i) bits[static_cast<size_t>(i)] = grid.occupied(i) ? '\1' : '\0';
  const std::vector<float>& values = grid.values();
  ADF_CHECK(static_cast<std::int64_t>(values.size()) == n, "occupancy grid: values and cells differ");
  // The header's own length enters values_offset: pad the offset field to a fixed width.
  auto header_with = [&](std::int64_t offset) {
    char buffer[512];
    std::snprintf(buffer, sizeof buffer,
                  "{\"format\":\"%s\",\"version\":%d,\"resolution\":%d,\"extent\":\"contracted [-2,2]^3\","
                  "\"order\":\"x-major (ix*R+iy)*R+iz\",\"threshold\":%.9g,\"update_count\":%llu,"
                  "\"occupied\":%lld,\"values_offset\":%016lld}\n",
                  kOccupancyFormat, kOccupancyVersion, grid.resolution(), static_cast<double>(grid.threshold()),
                  static_cast<unsigned long long>(grid.update_count()),
                  static_cast<long long>(grid.occupied_count()), static_cast<long long>(offset));
    return std::string(buffer);
  };
  const std::int64_t header_size = static_cast<std::int64_t>(header_with(0).size());
  const std::string header = header_with(header_size + n);
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream f(tmp, std::ios::binary);
    f.write(header.data(), static_cast<std::streamsize>(header.size()));
    f.write(bits.data(), static_cast<std::streamsize>(bits.size()));
    // Little-endian float32: the in-memory layout on every platform this builds for (x86-64, arm64).
    f.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(float)));
    if (!f) throw_input_error(path.string(), "write", "could not write the occupancy grid");
  });
}

std::vector<std::uint8_t> read_occupancy_bits(const std::filesystem::path& path, int& resolution) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw_input_error(path.string(), "file", "cannot open the occupancy grid (run adf extract)");
  std::string header;
  std::getline(f, header);
  if (header.find(std::string("\"format\":\"") + kOccupancyFormat + "\"") == std::string::npos)
    throw_input_error(path.string(), "format", "expected an adf occupancy grid header");
  if (header.find("\"version\":" + std::to_string(kOccupancyVersion) + ",") == std::string::npos)
    throw_input_error(path.string(), "version", "expected version " + std::to_string(kOccupancyVersion));
  const size_t at = header.find("\"resolution\":");
  if (at == std::string::npos) throw_input_error(path.string(), "resolution", "missing");
  resolution = std::atoi(header.c_str() + at + std::strlen("\"resolution\":"));
  if (resolution < 1 || resolution > 1024)
    throw_input_error(path.string(), "resolution", "expected 1..1024, got " + std::to_string(resolution));
  const size_t n = static_cast<size_t>(resolution) * static_cast<size_t>(resolution) * static_cast<size_t>(resolution);
  std::vector<std::uint8_t> bits(n);
  f.read(reinterpret_cast<char*>(bits.data()), static_cast<std::streamsize>(n));
  if (static_cast<size_t>(f.gcount()) != n)
    throw_input_error(path.string(), "occupancy", "truncated: expected " + std::to_string(n) + " cells");
  return bits;
}

}  // namespace adf
