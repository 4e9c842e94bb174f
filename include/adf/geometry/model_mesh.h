#pragma once
// A trained model's surface as a triangle mesh (what `adf extract` writes), and its occupancy
// grid on disk beside the model.
//
// Region: the working frame's box [-1,1]^3, the identity region of the scene contraction
// (field/contraction.h). It holds the region of interest (the unit ball of the normalisation),
// and inside it the occupancy cells are axis-aligned boxes of the working frame, so the
// "occupied block" test below is exact cell overlap. The contracted background beyond it is
// not meshed (its cells stretch like |x|^2 and would give a distorted, unbounded mesh).
//
// Threshold: the iso level is on sigma in working-frame units (1 / working unit). The default
// 10 makes a slab 0.1 working units thick (about 5% of the region's width) keep exp(-1) of the
// light: low enough that the surface sits where a ray's weight begins to rise (the front of
// the opaque shell, a fraction of a lattice cell before the midpoint depth at resolution 256),
// high enough that the faint haze a NeRF leaves in free space (sigma ~ 0.1..1) stays below it.
//
// Restriction: a block of lattice cells is evaluated only when some occupancy cell overlapping
// it (closed boxes) is occupied; elsewhere the density is taken as 0 (mesh_extraction.h).
//
// Background mesh (extract_background_mesh): the same iso-surface beyond the unit box, where
// the synth room's walls and a real capture's surroundings lie. It is extracted on a lattice
// over the contracted cube [-2,2]^3 (field/contraction.h), where the background has bounded
// extent and the occupancy grid's cells are boxes, and its vertices are mapped back with
// uncontract(). Triangles inside the unit box (meshed finer by extract_model_mesh) and beyond
// |u|_inf = background_max_contracted (the last cells of the cube stretch to infinity) are
// dropped. It is the hybrid renderer's empty-space skip for rays that miss the foreground, not
// a mesh to inspect (its cells grow like |x|_inf^2 in the working frame): `adf extract` writes
// it to MODEL/background_mesh.ply, without colours.
//
// Visibility: with visible_only, triangles that no camera of the capture sees (the first hit of
// some pixel-centre ray of some view in model.views, training or held out), and that share no
// vertex with one that is seen, are dropped. A field is free to put anything where no camera looks (inside solids, behind walls,
// under objects): that is no surface of the scene and would only mislead a user inspecting it.
//
// Colours: each vertex gets the colour the field renders along the ray that looks at it
// along its inward normal (the area-weighted vertex normal, triangles face away from matter),
// started color_probe_distance outside the surface: the colour a camera facing the surface
// head-on would see, occupancy-grid marching as field_renderer.h does, of the model as it is
// (RenderModel::borrow: the trained grid, the field's own precision).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "adf/core/pose.h"
#include "adf/field/model.h"
#include "adf/field/render_model.h"
#include "adf/geometry/mesh_extraction.h"
#include "adf/geometry/triangle_mesh.h"

namespace adf {

class EmbreeScene;

enum class MeshFrame {
  World,  // the input scene's world frame and units (overlays the user's own data)
  Work,   // the model's working frame (what the renderers and Embree use)
};

struct ModelMeshOptions {
  int resolution = 256;            // lattice cells across [-1,1]^3, in [2, 2048]
  float density_threshold = 10.0f; // iso level on sigma, 1 / working-frame units (see above); > 0
  std::size_t target_faces = 0;    // decimate to about this many faces (0 = none)
  double min_component_fraction = 0.05;  // drop pieces smaller than this fraction of the largest
  bool colors = true;              // vertex colours from the field
  float color_probe_distance = 0.05f;  // working units outside the surface where colour rays start; > 0
  MeshFrame frame = MeshFrame::World;
  bool visible_only = true;               // drop what no training camera sees (see above)
  bool background = true;                 // adf extract: also write MODEL/background_mesh.ply
  // Lattice cells across the contracted cube [-2,2]^3, in [2, 2048]; 0: the same as resolution
  // (the contracted lattice is then half as fine inside the unit box, where it is dropped).
  int background_resolution = 0;
  float background_max_contracted = 1.9f; // keep triangles with |u|_inf below this, in (1, 2) (1.9: |x|_inf 10)
  std::string source = "model";    // names the model in errors (e.g. its folder)

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

// Throws InputError (naming options.source) when the surface is empty, i.e. nothing inside
// [-1,1]^3 is above the threshold (or everything is). progress: as mesh_extraction.h, with the
// extra stage "color".
TriangleMesh extract_model_mesh(const field::Model& model, const ModelMeshOptions& options,
                                const ExtractionProgressFn& progress = {}, ExtractionStats* stats = nullptr);

// The background mesh (see above) in options.frame, without colours; resolution, colors and
// target_faces are ignored (background_resolution is used). Empty (no triangles) when nothing
// beyond the unit box is above the threshold: a scene without background is valid.
TriangleMesh extract_background_mesh(const field::Model& model, const ModelMeshOptions& options,
                                     const ExtractionProgressFn& progress = {});

// The shell of extract_background_mesh for any density: density_work(x) in the working frame,
// occupied_contracted(lo, hi) a conservative test on boxes of the contracted cube (empty: all
// occupied). The mesh is in the working frame. For tests and for fields other than Model.
TriangleMesh extract_background_surface(const DensityFn& density_work, const OccupancyFn& occupied_contracted,
                                        const ModelMeshOptions& options, const ExtractionProgressFn& progress = {});

// MODEL/background_mesh.ply.
std::filesystem::path background_mesh_path(const std::filesystem::path& model_dir);

// What the hybrid renderer casts rays against: MODEL/mesh.ply plus MODEL/background_mesh.ply
// when it exists, in the world frame, without colours. Throws InputError naming the file when
// mesh.ply is missing or unreadable.
TriangleMesh read_render_mesh(const std::filesystem::path& model_dir);

// The triangles of mesh_work (working frame) that a pixel-centre ray of one of the views sees
// first, plus those sharing a vertex with them; unreferenced vertices are dropped, colours kept.
// poses[i] is the cam_from_world of views with camera cameras[camera_index[i]].
TriangleMesh keep_visible_triangles(const TriangleMesh& mesh_work, const std::vector<Camera>& cameras,
                                    const std::vector<int>& camera_index, const std::vector<Rigid3d>& poses,
                                    const Sim3d& work_from_world);

// mesh_world mapped to the working frame by model.work_from_world(), as an Embree scene (one BVH
// build, shareable by a HybridRenderer and a HybridOcclusion). Throws InputError naming `user`
// when the mesh has no triangles.
std::shared_ptr<const EmbreeScene> make_work_scene(const field::RenderModel& model,
                                                   const TriangleMesh& mesh_world, const std::string& user);

// Maps every vertex by a similarity (e.g. model.work_from_world to bring a world-frame mesh
// into the working frame). Triangles and colours are kept; a positive scale keeps orientation.
TriangleMesh transform_mesh(const TriangleMesh& mesh, const Sim3d& b_from_a);

// The occupancy grid beside the model: MODEL/occupancy.bin. Layout: one line of JSON
// terminated by '\n', {"format":"adf-occupancy","version":1,"resolution":R,"extent":
// "contracted [-2,2]^3","order":"x-major (ix*R+iy)*R+iz","threshold":tau,"update_count":k,
// "occupied":n,"values_offset":bytes}, then R^3 occupancy bytes (0/1, cell_index order), then
// R^3 little-endian float32 cell values (optical thickness per march step, occupancy_grid.h),
// starting values_offset bytes into the file. Written atomically.
std::filesystem::path occupancy_grid_path(const std::filesystem::path& model_dir);
void save_occupancy_grid(const std::filesystem::path& path, const field::OccupancyGrid& grid);

// Reads the bitfield of a file written by save_occupancy_grid: R^3 bytes in cell_index order.
// Throws InputError naming the file when it is missing, has another format or is truncated.
std::vector<std::uint8_t> read_occupancy_bits(const std::filesystem::path& path, int& resolution);

}  // namespace adf
