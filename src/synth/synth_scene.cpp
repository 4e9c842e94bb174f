#include "adf/synth/synth_scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "adf/core/error.h"
#include "adf/synth/camera_path.h"
#include "adf/synth/shapes.h"

namespace adf {
namespace {

// The room and the region the objects and cameras live in (metres).
const Eigen::Vector3f kRoomMin(-4.5f, -4.0f, 0.0f);
const Eigen::Vector3f kRoomMax(4.5f, 4.0f, 3.2f);
// The unbounded layout: the same objects on open ground, buildings between 10 and 30 m away,
// everything enclosed 40 m away (walls and a sky 25 m up: every ray still hits something).
const Eigen::Vector3f kWorldMin(-40.0f, -40.0f, 0.0f);
const Eigen::Vector3f kWorldMax(40.0f, 40.0f, 25.0f);
constexpr int kBuildings = 12;
constexpr float kObjectDisk = 1.7f;   // objects' footprints stay within this radius of the origin
constexpr float kObjectGap = 0.12f;   // between footprints
constexpr double kOrbitMinRadius = 2.6, kOrbitMaxRadius = 3.3;
constexpr double kOrbitMinHeight = 0.9, kOrbitMaxHeight = 2.0;

// The textures' finest wavelength spans >= 2 * kMinFeaturePx pixels (a light and a dark band of
// kMinFeaturePx each) from the farthest view, at the default resolution and field of view.
constexpr float kMinFeaturePx = 3.0f;
constexpr float kDefaultFocalPx = 346.41f;  // 200 / tan(30 deg): 400 px wide, 60 deg
float min_wavelength_for(float farthest_distance) { return 2.0f * kMinFeaturePx * farthest_distance / kDefaultFocalPx; }
// Noise textures are mip-mapped by the renderer, so their finest octave is what a view resolves
// from 1 m: 2 * kMinFeaturePx pixels of this resolution's focal length.
float noise_min_wavelength(const SynthOptions& o) {
  const double focal_px = 0.5 * o.width / std::tan(0.5 * o.fov_x_deg * std::numbers::pi / 180.0);
  return static_cast<float>(2.0 * static_cast<double>(kMinFeaturePx) / focal_px);
}

struct Placed {
  ShapeMesh shape;       // local frame, the footprint centred on the z axis, resting on z = 0
  float footprint = 0;   // radius in xy
  float top = 0;         // height above the floor
  std::string kind;
};

Rigid3d rotation_about(const Eigen::Vector3d& axis, double angle) {
  Rigid3d r;
  r.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return r;
}

Placed make_object(int kind, SynthRng& rng, float scale) {
  Placed p;
  switch (kind) {
    case 0: {
      const float r = scale * static_cast<float>(rng.uniform(0.3, 0.5));
      p.shape = make_sphere(r, 48, 96);
      p.shape.transform(Rigid3d{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, r)});
      p.footprint = r;
      p.top = 2 * r;
      p.kind = "sphere";
      break;
    }
    case 1: {
      const Eigen::Vector3f h = scale * Eigen::Vector3d(rng.uniform(0.2, 0.4), rng.uniform(0.2, 0.4), rng.uniform(0.2, 0.45)).cast<float>();
      p.shape = make_box(h, 0.05f);
      Rigid3d pose = rotation_about(Eigen::Vector3d::UnitZ(), rng.uniform(0.0, std::numbers::pi));
      pose.translation = Eigen::Vector3d(0, 0, h.z());
      p.shape.transform(pose);
      p.footprint = std::hypot(h.x(), h.y());
      p.top = 2 * h.z();
      p.kind = "box";
      break;
    }
    case 2: {
      const float r = scale * static_cast<float>(rng.uniform(0.18, 0.32));
      const float height = scale * static_cast<float>(rng.uniform(0.6, 1.2));
      p.shape = make_cylinder(r, height, 96, 24);
      p.footprint = r;
      p.top = height;
      p.kind = "cylinder";
      break;
    }
    default: {
      const float major = scale * static_cast<float>(rng.uniform(0.3, 0.42));
      const float minor = scale * static_cast<float>(rng.uniform(0.09, 0.14));
      p.shape = make_torus(major, minor, 96, 40);
      if (rng.uniform() < 0.5) {  // lying on the floor
        p.shape.transform(Rigid3d{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, minor)});
        p.footprint = major + minor;
        p.top = 2 * minor;
      } else {  // standing upright, turned about z
        Rigid3d pose = rotation_about(Eigen::Vector3d::UnitZ(), rng.uniform(0.0, std::numbers::pi)) *
                       rotation_about(Eigen::Vector3d::UnitX(), 0.5 * std::numbers::pi);
        pose.translation = Eigen::Vector3d(0, 0, major + minor);
        p.shape.transform(pose);
        p.footprint = major + minor;
        p.top = 2 * (major + minor);
      }
      p.kind = "torus";
      break;
    }
  }
  return p;
}

// Footprint centres in the disk without overlaps; shrinks the objects when the seed's sizes do
// not fit (deterministically).
std::vector<Eigen::Vector2f> place_footprints(const std::vector<float>& footprints, SynthRng& rng, bool& ok) {
  std::vector<Eigen::Vector2f> centers;
  for (const float f : footprints) {
    bool placed = false;
    for (int attempt = 0; attempt < 400 && !placed; ++attempt) {
      const double a = rng.uniform(0.0, 2.0 * std::numbers::pi);
      const double r = std::sqrt(rng.uniform()) * static_cast<double>(std::max(0.0f, kObjectDisk - f));
      const Eigen::Vector2f c(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)));
      placed = true;
      for (std::size_t k = 0; k < centers.size() && placed; ++k)
        placed = (c - centers[k]).norm() >= f + footprints[k] + kObjectGap;
      if (placed) centers.push_back(c);
    }
    if (!placed) {
      ok = false;
      return {};
    }
  }
  ok = true;
  return centers;
}

}  // namespace

Eigen::Vector3f SynthScene::shading_normal(int prim_id, float u, float v) const {
  const Eigen::Vector3i& tri = mesh.triangles[static_cast<std::size_t>(prim_id)];
  const Eigen::Vector3f n = (1.0f - u - v) * shading_normals[static_cast<std::size_t>(tri[0])] +
                            u * shading_normals[static_cast<std::size_t>(tri[1])] +
                            v * shading_normals[static_cast<std::size_t>(tri[2])];
  const float length = n.norm();
  return length > 0.0f ? Eigen::Vector3f(n / length) : mesh.triangle_normal(prim_id);
}

// Boxes standing on the ground around the objects, 10-30 m from the origin.
std::vector<Placed> make_buildings(SynthRng& rng) {
  std::vector<Placed> out;
  for (int k = 0; k < kBuildings; ++k) {
    const Eigen::Vector3f h = Eigen::Vector3d(rng.uniform(1.0, 4.0), rng.uniform(1.0, 4.0), rng.uniform(1.5, 6.0)).cast<float>();
    Placed p;
    p.shape = make_box(h, 0.5f);
    const double azimuth = 2.0 * std::numbers::pi * (k + rng.uniform(0.0, 0.6)) / kBuildings;
    const double distance = rng.uniform(10.0, 30.0);
    Rigid3d pose = rotation_about(Eigen::Vector3d::UnitZ(), rng.uniform(0.0, std::numbers::pi));
    pose.translation = Eigen::Vector3d(distance * std::cos(azimuth), distance * std::sin(azimuth), h.z());
    p.shape.transform(pose);
    p.footprint = std::hypot(h.x(), h.y());
    p.top = 2 * h.z();
    p.kind = "building";
    out.push_back(std::move(p));
  }
  return out;
}

SynthScene build_synth_scene(const SynthOptions& options) {
  options.check();
  SynthRng rng(hash_combine(options.seed, 0x5CE4E));
  SynthScene scene;
  const bool unbounded = options.layout == "unbounded";
  const bool noise = options.texture == "noise";
  const Eigen::Vector3f world_min = unbounded ? kWorldMin : kRoomMin, world_max = unbounded ? kWorldMax : kRoomMax;
  scene.room = Eigen::AlignedBox3f(world_min, world_max);

  // Objects: 5 .. 7, every kind at least once.
  const int count = 5 + rng.below(3);
  std::vector<int> kinds = {0, 1, 2, 3};
  while (static_cast<int>(kinds.size()) < count) kinds.push_back(rng.below(4));
  for (int i = static_cast<int>(kinds.size()) - 1; i > 0; --i) std::swap(kinds[static_cast<std::size_t>(i)], kinds[static_cast<std::size_t>(rng.below(i + 1))]);
  std::vector<Placed> objects;
  std::vector<Eigen::Vector2f> centers;
  for (float scale = 1.0f;; scale *= 0.9f) {
    ADF_CHECK(scale > 0.2f, "synth: cannot place the objects");
    objects.clear();
    std::vector<float> footprints;
    for (const int kind : kinds) {
      objects.push_back(make_object(kind, rng, scale));
      footprints.push_back(objects.back().footprint);
    }
    bool ok = false;
    centers = place_footprints(footprints, rng, ok);
    if (ok) break;
  }

  // Materials: the room's six parts, then one per object. Surfaces farther from the cameras get
  // coarser wave textures so that every view resolves them; noise textures go down to what a
  // view resolves from 1 m and are mip-mapped.
  const float room_far = (kRoomMax - kRoomMin).norm();
  const float object_far = static_cast<float>(kOrbitMaxRadius) + kObjectDisk + 0.5f;
  const auto texture = [&](float wave_min, float wave_span, float noise_max) {
    if (!noise) return random_solid_texture(rng, {wave_min, wave_span * wave_min, 8});
    SolidTextureOptions o;
    o.kind = TextureKind::Noise;
    o.min_wavelength = noise_min_wavelength(options);
    o.max_wavelength = std::max(noise_max, o.min_wavelength);
    return random_solid_texture(rng, o);
  };
  for (int part = 0; part < 6; ++part)
    scene.materials.push_back(texture(min_wavelength_for(unbounded ? (kWorldMax - kWorldMin).norm() : room_far), 12.0f,
                                      unbounded ? 8.0f : 3.0f));
  for (std::size_t i = 0; i < objects.size(); ++i)
    scene.materials.push_back(texture(min_wavelength_for(object_far), 10.0f, 0.6f));
  std::vector<Placed> buildings;
  if (unbounded) {
    buildings = make_buildings(rng);
    for (std::size_t i = 0; i < buildings.size(); ++i) scene.materials.push_back(texture(min_wavelength_for(40.0f), 10.0f, 3.0f));
  }

  // Geometry: the room then the objects (then the buildings), with per-vertex materials.
  std::vector<int> vertex_material;
  ShapeMesh all = make_room(world_min, world_max, unbounded ? 2.0f : 0.25f, unbounded ? 1.0f : 0.1f, vertex_material);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    Placed& p = objects[i];
    p.shape.transform(Rigid3d{Eigen::Matrix3d::Identity(), Eigen::Vector3d(centers[i].x(), centers[i].y(), 0.0)});
    all.append(p.shape);
    vertex_material.resize(all.mesh.vertices.size(), 6 + static_cast<int>(i));
    const float half_height = 0.5f * p.top;
    scene.objects.push_back(SynthObject{p.kind, Eigen::Vector3f(centers[i].x(), centers[i].y(), half_height),
                                        std::hypot(p.footprint, half_height), 6 + static_cast<int>(i)});
  }
  for (std::size_t i = 0; i < buildings.size(); ++i) {
    all.append(buildings[i].shape);
    vertex_material.resize(all.mesh.vertices.size(), 6 + static_cast<int>(objects.size() + i));
  }
  scene.mesh = std::move(all.mesh);
  scene.shading_normals = std::move(all.normals);
  scene.triangle_material.reserve(scene.mesh.triangles.size());
  for (const Eigen::Vector3i& tri : scene.mesh.triangles)
    scene.triangle_material.push_back(vertex_material[static_cast<std::size_t>(tri[0])]);
  scene.mesh.colors.reserve(scene.mesh.vertices.size());
  for (std::size_t v = 0; v < scene.mesh.vertices.size(); ++v)
    scene.mesh.colors.push_back(scene.materials[static_cast<std::size_t>(vertex_material[v])].albedo(scene.mesh.vertices[v]));

  // Light near the ceiling, off-centre so that objects cast visible shadows (unbounded: high
  // above, a low sun).
  if (unbounded)
    scene.light_position = Eigen::Vector3d(rng.uniform(-12.0, 12.0), rng.uniform(-12.0, 12.0), 20.0).cast<float>();
  else
    scene.light_position = Eigen::Vector3d(rng.uniform(-1.8, 1.8), rng.uniform(-1.8, 1.8), static_cast<double>(kRoomMax.z()) - 0.35).cast<float>();

  // Cameras around the objects' centre.
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
  for (const SynthObject& o : scene.objects) target += o.center;
  target /= static_cast<float>(scene.objects.size());
  OrbitOptions orbit;
  orbit.target = target.cast<double>();
  orbit.min_radius = kOrbitMinRadius;
  orbit.max_radius = kOrbitMaxRadius;
  orbit.min_height = kOrbitMinHeight;
  orbit.max_height = kOrbitMaxHeight;
  scene.camera = make_pinhole_camera(options.width, options.height, options.fov_x_deg);
  scene.cam_from_world = make_orbit_cameras(options.views, orbit, rng);
  for (const Rigid3d& pose : scene.cam_from_world) {
    const Eigen::Vector3f eye = camera_center(pose).cast<float>();
    ADF_CHECK(scene.room.contains(eye), "synth: a camera outside the room");
    for (const SynthObject& o : scene.objects)
      ADF_CHECK((eye - o.center).norm() > o.bounding_radius + 0.3f, "synth: a camera too close to an object");
  }
  return scene;
}

}  // namespace adf
