// The procedural scene itself: closed, outward-facing shapes, a room seen from inside, cameras
// clear of the objects, textures within range, renders without misses.
#include "adf/synth/synth_scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "adf/core/error.h"
#include "adf/geometry/embree_scene.h"
#include "adf/synth/camera_path.h"
#include "adf/synth/renderer.h"
#include "adf/synth/shapes.h"

namespace adf {
namespace {

Eigen::Vector3f unit_from(SynthRng& rng) {
  double x, y, z;
  rng.unit_vector(x, y, z);
  return Eigen::Vector3d(x, y, z).cast<float>();
}

// Rays from an interior point must all hit (closed) and see the inside of outward faces.
void expect_closed_outward(const ShapeMesh& shape, const Eigen::Vector3f& inside, const char* name) {
  const EmbreeScene embree(shape.mesh);
  SynthRng rng(17);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3f d = unit_from(rng);
    const Hit hit = embree.intersect(inside, d);
    ASSERT_TRUE(hit.hit()) << name << ": a ray leaks out";
    EXPECT_GT(hit.normal.dot(d), 0.0f) << name << ": a triangle faces inwards";
    const Eigen::Vector3f n = shape.mesh.triangles.empty() ? Eigen::Vector3f::Zero() : hit.normal;
    // 0.5: interpolated shading normals stay within 60 degrees of the face normal on these meshes.
    const Eigen::Vector3i& tri = shape.mesh.triangles[static_cast<std::size_t>(hit.prim_id)];
    EXPECT_GT(shape.normals[static_cast<std::size_t>(tri[0])].dot(n), 0.5f) << name;
  }
}

TEST(SynthShapes, ClosedAndOutwardFacing) {
  expect_closed_outward(make_sphere(0.5f, 24, 48), {0.1f, 0.0f, -0.2f}, "sphere");
  expect_closed_outward(make_box({0.3f, 0.2f, 0.4f}, 0.05f), {0.05f, 0.05f, 0.0f}, "box");
  expect_closed_outward(make_cylinder(0.3f, 1.0f, 48, 8), {0.0f, 0.1f, 0.5f}, "cylinder");
  // A torus's interior: a point inside the tube.
  expect_closed_outward(make_torus(0.4f, 0.1f, 64, 24), {0.4f, 0.0f, 0.02f}, "torus");
}

TEST(SynthShapes, RoomFacesInwardsWithoutLeaks) {
  std::vector<int> part;
  ShapeMesh room = make_room({-2, -1, 0}, {2, 1, 1.5f}, 0.3f, 0.1f, part);
  ASSERT_EQ(part.size(), room.mesh.vertices.size());
  const EmbreeScene embree(room.mesh);
  SynthRng rng(3);
  for (int k = 0; k < 2000; ++k) {
    // Origins near the corners are the likeliest to find a leak.
    const Eigen::Vector3f o(static_cast<float>(rng.uniform(-1.99, 1.99)), static_cast<float>(rng.uniform(-0.99, 0.99)),
                            static_cast<float>(rng.uniform(0.01, 1.49)));
    const Eigen::Vector3f d = unit_from(rng);
    const Hit hit = embree.intersect(o, d);
    ASSERT_TRUE(hit.hit());
    EXPECT_LT(hit.normal.dot(d), 0.0f);  // inward normals face the viewer inside
  }
}

TEST(SynthScene, DeterministicAndWellFormed) {
  SynthOptions o;
  o.views = 12;
  o.width = 80;
  o.height = 60;
  o.seed = 9;
  const SynthScene a = build_synth_scene(o);
  const SynthScene b = build_synth_scene(o);
  ASSERT_EQ(a.mesh.vertices, b.mesh.vertices);
  ASSERT_EQ(a.cam_from_world.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(a.cam_from_world[i].matrix(), b.cam_from_world[i].matrix());
  EXPECT_GE(a.objects.size(), 5u);
  EXPECT_LE(a.objects.size(), 7u);
  a.mesh.check_valid();
  EXPECT_EQ(a.shading_normals.size(), a.mesh.vertices.size());
  EXPECT_EQ(a.triangle_material.size(), a.mesh.triangles.size());
  // The geometry does not depend on the resolution.
  o.width = 40;
  o.height = 30;
  EXPECT_EQ(build_synth_scene(o).mesh.vertices, a.mesh.vertices);
  // Objects do not interpenetrate: bounding footprints apart (a loose proxy: centres apart).
  for (std::size_t i = 0; i < a.objects.size(); ++i)
    for (std::size_t k = i + 1; k < a.objects.size(); ++k)
      EXPECT_GT((a.objects[i].center.head<2>() - a.objects[k].center.head<2>()).norm(), 0.2f);
  // Cameras inside the room, outside every object, looking at the objects (the centre of the
  // objects projects inside the image).
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  for (const SynthObject& obj : a.objects) centroid += obj.center;
  centroid /= static_cast<float>(a.objects.size());
  for (const Rigid3d& pose : a.cam_from_world) {
    const Eigen::Vector3f eye = camera_center(pose).cast<float>();
    EXPECT_TRUE(a.room.contains(eye));
    for (const SynthObject& obj : a.objects) EXPECT_GT((eye - obj.center).norm(), obj.bounding_radius);
    const Eigen::Vector3d x_in_cam = pose * centroid.cast<double>();
    ASSERT_GT(x_in_cam.z(), 0.0);
    const Eigen::Vector2d px = a.camera.project(x_in_cam);
    EXPECT_GT(px.x(), 0.0);
    EXPECT_LT(px.x(), a.camera.width);
    EXPECT_GT(px.y(), 0.0);
    EXPECT_LT(px.y(), a.camera.height);
  }
  // Vertex colours are the albedo, in range.
  for (const Eigen::Vector3f& c : a.mesh.colors) {
    EXPECT_GE(c.minCoeff(), kMinAlbedo - 1e-5f);  // 1e-5: float sums of sinusoids
    EXPECT_LE(c.maxCoeff(), kMaxAlbedo + 1e-5f);
  }
}

TEST(SynthTexture, StaysInRangeAndVaries) {
  SynthRng rng(4);
  const SolidTexture t = random_solid_texture(rng, {0.1f, 1.0f, 8});
  ASSERT_EQ(t.waves.size(), 8u);
  SynthRng points(5);
  float lo = 1.0f, hi = 0.0f;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector3f x = Eigen::Vector3d(points.uniform(-5, 5), points.uniform(-5, 5), points.uniform(-5, 5)).cast<float>();
    const Eigen::Vector3f c = t.albedo(x);
    lo = std::min(lo, c.minCoeff());
    hi = std::max(hi, c.maxCoeff());
  }
  EXPECT_GE(lo, kMinAlbedo - 1e-5f);  // 1e-5: float sums of sinusoids
  EXPECT_LE(hi, kMaxAlbedo + 1e-5f);
  EXPECT_GT(hi - lo, 0.2f);  // a textured, not flat, colour
  for (const SolidWave& w : t.waves) {
    EXPECT_LE(w.cycles_per_metre, 1.0f / 0.1f + 1e-3f);  // 1e-3: float of 1 / wavelength
    EXPECT_GE(w.cycles_per_metre, 1.0f - 1e-3f);
  }
}

// Noise textures: in range, with detail at every octave, and mip-mapped: a footprint larger than
// the finer octaves leaves only the coarse ones (a smoother albedo), a huge one the base colour.
TEST(SynthTexture, NoiseHasDetailAtEveryScaleAndFadesWithTheFootprint) {
  SynthRng rng(6);
  SolidTextureOptions o;
  o.kind = TextureKind::Noise;
  o.min_wavelength = 0.01f;
  o.max_wavelength = 1.28f;
  const SolidTexture t = random_solid_texture(rng, o);
  ASSERT_EQ(t.octaves.size(), 8u);  // 1.28 m down to 0.01 m, halving
  EXPECT_TRUE(t.waves.empty());
  SynthRng points(7);
  float lo = 1.0f, hi = 0.0f;
  double fine_step = 0.0, coarse_step = 0.0;  // mean change over 2 mm, at full detail and beyond 0.1 m
  for (int k = 0; k < 4000; ++k) {
    const Eigen::Vector3f x = Eigen::Vector3d(points.uniform(-5, 5), points.uniform(-5, 5), points.uniform(-5, 5)).cast<float>();
    const Eigen::Vector3f dx(0.002f, 0.0f, 0.0f);
    const Eigen::Vector3f c = t.albedo(x);
    lo = std::min(lo, c.minCoeff());
    hi = std::max(hi, c.maxCoeff());
    fine_step += static_cast<double>((t.albedo(x + dx) - c).norm());
    coarse_step += static_cast<double>((t.albedo(x + dx, 0.05f) - t.albedo(x, 0.05f)).norm());
    // A footprint beyond every octave (>= 1.28 / 2 m): the base colour.
    EXPECT_LT((t.albedo(x, 1.0f) - t.base).norm(), 1e-6f);
  }
  EXPECT_GE(lo, kMinAlbedo);
  EXPECT_LE(hi, kMaxAlbedo);
  EXPECT_GT(hi - lo, 0.5f);  // contrast: 3 sigma of the octaves' sum spans most of the range
  // Octaves below 0.1 m carry the fine detail: without them a 2 mm step changes the albedo less.
  EXPECT_GT(fine_step, 2.0 * coarse_step);
}

// The unbounded layout: every pixel still hits something, the far surroundings are tens of
// metres away, and the cameras orbit the same objects.
TEST(SynthScene, UnboundedLayoutHasFarSurroundings) {
  SynthOptions o;
  o.views = 6, o.width = 48, o.height = 36, o.layout = "unbounded", o.texture = "noise";
  const SynthScene scene = build_synth_scene(o);
  EXPECT_GT(scene.room.sizes().x(), 60.0f);
  const EmbreeScene embree(scene.mesh);
  const RenderedView view = render_view(scene, embree, 3, {2, 1, true});
  float far = 0.0f;
  for (const float d : view.depth_z.data) {
    ASSERT_TRUE(std::isfinite(d));
    far = std::max(far, d);
  }
  EXPECT_GT(far, 10.0f);
  o.layout = "nowhere";
  EXPECT_THROW(o.check(), InputError);
  o.layout = "room", o.texture = "fur";
  EXPECT_THROW(o.check(), InputError);
}

TEST(SynthRender, EveryPixelHitsAndShadingIsViewIndependent) {
  SynthOptions o;
  o.views = 4;
  o.width = 40;
  o.height = 30;
  const SynthScene scene = build_synth_scene(o);
  const EmbreeScene embree(scene.mesh);
  const RenderedView view = render_view(scene, embree, 2, {2, 1, true});
  for (const float d : view.depth_z.data) {
    EXPECT_TRUE(std::isfinite(d));
    EXPECT_GT(d, 0.3f);  // nothing closer than 0.3 m to a camera
  }
  // The same surface point shaded along two different rays gives the same colour.
  const Eigen::Vector3f eye0 = camera_center(scene.cam_from_world[0]).cast<float>();
  const Eigen::Vector3f eye1 = camera_center(scene.cam_from_world[1]).cast<float>();
  SynthRng rng(8);
  int compared = 0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3f target = scene.objects[static_cast<std::size_t>(k) % scene.objects.size()].center +
                                   0.3f * unit_from(rng);
    const Hit h0 = embree.intersect(eye0, target - eye0);
    if (!h0.hit()) continue;
    const Eigen::Vector3f x = eye0 + h0.t * (target - eye0);
    const Hit h1 = embree.intersect(eye1, x - eye1);
    if (!h1.hit() || h1.prim_id != h0.prim_id) continue;  // occluded from view 1
    const Eigen::Vector3f c0 = shade_point(scene, embree, eye0, target - eye0, h0, true);
    const Eigen::Vector3f c1 = shade_point(scene, embree, eye1, x - eye1, h1, true);
    // 1e-3: the two float hits of one point differ by ~1e-6 m; shadow-ray terminators aside.
    EXPECT_LT((c0 - c1).cwiseAbs().maxCoeff(), 1e-3f) << k;
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

}  // namespace
}  // namespace adf
