#pragma once
// The procedural scene of `adf synth`: a room (a box seen from inside) with a handful of
// objects, solid-textured, lit by ambient light and one point light, and the cameras that film
// it. World frame: metres, +z up, the floor at z = 0.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/pose.h"
#include "adf/geometry/triangle_mesh.h"
#include "adf/synth/solid_texture.h"
#include "adf/synth/synth_options.h"

namespace adf {

struct SynthObject {
  std::string kind;                // "sphere", "box", "cylinder", "torus"
  Eigen::Vector3f center;          // of the bounding sphere
  float bounding_radius = 0.0f;
  int material = 0;
};

struct SynthScene {
  TriangleMesh mesh;                              // world frame; colours = albedo at the vertices
  std::vector<Eigen::Vector3f> shading_normals;   // per vertex, unit
  std::vector<int> triangle_material;             // into materials
  std::vector<SolidTexture> materials;            // 0 .. 5 the room's parts, then the objects
  std::vector<SynthObject> objects;
  Eigen::AlignedBox3f room;                       // the room's interior
  Eigen::Vector3f light_position = Eigen::Vector3f::Zero();  // point light, world frame
  float ambient = 0.3f;                           // shade = ambient + (1 - ambient) * diffuse

  Camera camera;                                  // shared by all views
  std::vector<Rigid3d> cam_from_world;            // one per view, OpenCV camera frame

  // footprint_m: the pixel's size at x_world (solid_texture.h), 0: none.
  Eigen::Vector3f albedo(int prim_id, const Eigen::Vector3f& x_world, float footprint_m = 0.0f) const {
    return materials[static_cast<std::size_t>(triangle_material[static_cast<std::size_t>(prim_id)])].albedo(x_world,
                                                                                                          footprint_m);
  }
  // Unit interpolated vertex normal at barycentrics (u, v) of triangle prim_id.
  Eigen::Vector3f shading_normal(int prim_id, float u, float v) const;
};

// Deterministic in options.seed; the geometry, textures and poses do not depend on the image
// resolution or sample count (only the intrinsics scale with the resolution).
SynthScene build_synth_scene(const SynthOptions& options);

}  // namespace adf
