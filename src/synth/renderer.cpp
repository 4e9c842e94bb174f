#include "adf/synth/renderer.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/synth/random.h"

namespace adf {
namespace {

constexpr float kMinColor = 0.02f, kMaxColor = 0.98f;
// Shadow rays start this far off the surface (metres) to clear their own triangle; the scene's
// features are centimetres and more.
constexpr float kShadowOffset = 1e-3f;

struct ViewFrame {
  Eigen::Matrix3d world_from_cam;
  Eigen::Vector3f origin;
};

// Direction in the world frame of the ray through continuous pixel (px, py), scaled so that
// its camera-frame z is 1 (t_ray = depth_z).
Eigen::Vector3f ray_direction(const SynthScene& scene, const ViewFrame& frame, double px, double py) {
  const Eigen::Vector3d d_cam = scene.camera.unproject({px, py});
  return (frame.world_from_cam * d_cam).cast<float>();
}

// Latin hypercube: n samples, one per row and column of an n x n grid, jittered in their cells.
void pixel_samples(std::uint64_t pixel_seed, int n, std::vector<float>& sx, std::vector<float>& sy,
                   std::vector<int>& permutation) {
  SynthRng rng(pixel_seed);
  permutation.resize(static_cast<std::size_t>(n));
  std::iota(permutation.begin(), permutation.end(), 0);
  for (int i = n - 1; i > 0; --i) std::swap(permutation[static_cast<std::size_t>(i)], permutation[static_cast<std::size_t>(rng.below(i + 1))]);
  sx.resize(static_cast<std::size_t>(n));
  sy.resize(static_cast<std::size_t>(n));
  const float inv_n = 1.0f / static_cast<float>(n);
  for (int s = 0; s < n; ++s) {
    sx[static_cast<std::size_t>(s)] = (static_cast<float>(s) + static_cast<float>(rng.uniform())) * inv_n;
    sy[static_cast<std::size_t>(s)] =
        (static_cast<float>(permutation[static_cast<std::size_t>(s)]) + static_cast<float>(rng.uniform())) * inv_n;
  }
}

std::uint8_t to_byte(float c) { return static_cast<std::uint8_t>(std::lround(std::clamp(c, kMinColor, kMaxColor) * 255.0f)); }

}  // namespace

Eigen::Vector3f shade_point(const SynthScene& scene, const EmbreeScene& embree, const Eigen::Vector3f& origin,
                            const Eigen::Vector3f& direction, const Hit& hit, bool shadows, float footprint_per_metre) {
  const Eigen::Vector3f x = origin + hit.t * direction;
  const Eigen::Vector3f to_light = scene.light_position - x;
  const float light_distance = to_light.norm();
  const Eigen::Vector3f l = to_light / light_distance;
  // The geometric normal turned towards the viewer's side: the outside of the objects, the
  // inside of the room, whatever the view.
  const Eigen::Vector3f n_front = hit.normal.dot(direction) < 0.0f ? hit.normal : Eigen::Vector3f(-hit.normal);
  const float n_dot_l = std::max(0.0f, scene.shading_normal(hit.prim_id, hit.u, hit.v).dot(l));
  float diffuse = n_front.dot(l) > 0.0f ? n_dot_l : 0.0f;
  if (diffuse > 0.0f && shadows &&
      embree.occluded(x + kShadowOffset * n_front, l, 0.0f, light_distance - 2.0f * kShadowOffset))
    diffuse = 0.0f;
  return scene.albedo(hit.prim_id, x, hit.t * footprint_per_metre) * (scene.ambient + (1.0f - scene.ambient) * diffuse);
}

RenderedView render_view(const SynthScene& scene, const EmbreeScene& embree, int view_index,
                         const RenderOptions& options) {
  ADF_CHECK(view_index >= 0 && view_index < static_cast<int>(scene.cam_from_world.size()), "render_view: bad view");
  ADF_CHECK(options.samples >= 1, "render_view: samples must be >= 1");
  const int width = scene.camera.width, height = scene.camera.height, spp = options.samples;
  const Rigid3d& cam_from_world = scene.cam_from_world[static_cast<std::size_t>(view_index)];
  const ViewFrame frame{cam_from_world.rotation.transpose(), camera_center(cam_from_world).cast<float>()};
  RenderedView out{Image8(width, height), ImageF(width, height, 1)};
  out.depth_z.channel_names = {"Z"};
  const std::uint64_t view_seed = hash_combine(hash_combine(options.seed, 0xAA5A), static_cast<std::uint64_t>(view_index));
  const float footprint_per_metre = static_cast<float>(1.0 / std::min(scene.camera.fx, scene.camera.fy));

  parallel_for(0, height, 1, [&](std::int64_t row) {
    const int y = static_cast<int>(row);
    // Depth through the pixel centres of this row.
    std::vector<MeshRay> rays(static_cast<std::size_t>(width));
    std::vector<Hit> hits(static_cast<std::size_t>(width));
    for (int x = 0; x < width; ++x) rays[static_cast<std::size_t>(x)] = MeshRay{frame.origin, ray_direction(scene, frame, x + 0.5, y + 0.5)};
    embree.intersect(rays, hits);
    for (int x = 0; x < width; ++x) {
      const Hit& hit = hits[static_cast<std::size_t>(x)];
      ADF_CHECK(hit.hit(), "synth: a pixel-centre ray missed the room");
      out.depth_z.at(x, y) = hit.t;
    }
    // Anti-aliased colour: spp jittered rays per pixel.
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(spp);
    rays.resize(n);
    hits.resize(n);
    std::vector<float> sx, sy;
    std::vector<int> permutation;
    for (int x = 0; x < width; ++x) {
      pixel_samples(hash_combine(hash_combine(view_seed, static_cast<std::uint64_t>(y)), static_cast<std::uint64_t>(x)), spp, sx,
                    sy, permutation);
      for (int s = 0; s < spp; ++s)
        rays[static_cast<std::size_t>(x * spp + s)] =
            MeshRay{frame.origin, ray_direction(scene, frame, x + static_cast<double>(sx[static_cast<std::size_t>(s)]),
                                            y + static_cast<double>(sy[static_cast<std::size_t>(s)]))};
    }
    embree.intersect(rays, hits);
    for (int x = 0; x < width; ++x) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (int s = 0; s < spp; ++s) {
        const std::size_t k = static_cast<std::size_t>(x * spp + s);
        ADF_CHECK(hits[k].hit(), "synth: a sample ray missed the room");
        sum += shade_point(scene, embree, rays[k].origin, rays[k].direction, hits[k], options.shadows, footprint_per_metre)
                   .cwiseMax(kMinColor)
                   .cwiseMin(kMaxColor);
      }
      const Eigen::Vector3f c = sum / static_cast<float>(spp);
      std::uint8_t* p = out.image.pixel(x, y);
      for (int k = 0; k < 3; ++k) p[k] = to_byte(c[k]);
    }
  });
  return out;
}

}  // namespace adf
