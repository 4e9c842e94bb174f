#include "adf/bake/pair_renderer.h"

#include "adf/core/error.h"
#include "adf/geometry/model_mesh.h"

namespace adf::bake {

const char* renderer_name(RendererChoice choice) {
  switch (choice) {
    case RendererChoice::Auto: return "auto";
    case RendererChoice::Field: return "field";
    case RendererChoice::Hybrid: return "hybrid";
  }
  return "auto";
}

RendererChoice parse_renderer(const std::string& name, const std::string& source) {
  for (RendererChoice c : {RendererChoice::Auto, RendererChoice::Field, RendererChoice::Hybrid})
    if (name == renderer_name(c)) return c;
  throw_input_error(source, "renderer", "expected field, hybrid or auto, got '" + name + "'");
}

field::FieldRenderOptions bake_field_render_options() {
  field::FieldRenderOptions options;
  options.transmittance_min = kBakeTransmittanceMin;
  return options;
}

HybridBakeOptions::HybridBakeOptions() {
  render.field = bake_field_render_options();
  texture = render;
  texture.band_step_scale = 2;
  occlusion.transmittance_min = kBakeTransmittanceMin;
}

PairRenderer::PairRenderer(const field::RenderModel& model) : model_(&model) {}

PairRenderer::PairRenderer(const field::RenderModel& model, const TriangleMesh& mesh_world,
                           const HybridBakeOptions& options)
    : model_(&model), texture_options_(options.texture) {
  texture_options_.check();
  // One BVH of the mesh serves both the frames' first hits and the AO queries.
  const std::shared_ptr<const EmbreeScene> scene = make_work_scene(model, mesh_world, "hybrid bake");
  hybrid_ = std::make_unique<HybridRenderer>(model, scene, options.render);
  occlusion_ = std::make_unique<HybridOcclusion>(model, scene, options.occlusion);
}

PairRenderer::~PairRenderer() = default;
PairRenderer::PairRenderer(PairRenderer&&) noexcept = default;

field::RenderedView PairRenderer::render_view(const Camera& camera, const Rigid3d& cam_from_world) const {
  if (hybrid_) return hybrid_->render_view(camera, cam_from_world);
  return field::render_view(*model_, camera, cam_from_world, field_options_);
}

Image8 PairRenderer::render_texture(const Camera& camera, const Rigid3d& cam_from_world) const {
  if (hybrid_) return hybrid_->render_view(camera, cam_from_world, texture_options_).rgb;
  return render_view(camera, cam_from_world).rgb;
}

std::vector<float> PairRenderer::occlusion_ao(const Rigid3d& cam_from_world_j,
                                              const std::vector<Eigen::Vector3d>& points_world,
                                              double margin_frac) const {
  if (occlusion_) return occlusion_->occlusion_ao(cam_from_world_j, points_world, margin_frac);
  return field_occlusion_ao(*model_, cam_from_world_j, points_world, margin_frac);
}

PairRenderer make_pair_renderer(const field::RenderModel& model, const TriangleMesh* mesh_world,
                                RendererChoice choice, const std::string& source,
                                const HybridBakeOptions& options) {
  const bool have_mesh = mesh_world != nullptr && !mesh_world->empty();
  if (choice == RendererChoice::Hybrid && !have_mesh)
    throw_input_error(source, "renderer",
                      "hybrid needs the model's mesh (MODEL/mesh.ply, written by adf extract); none was found");
  if (choice == RendererChoice::Field || !have_mesh) return PairRenderer(model);
  return PairRenderer(model, *mesh_world, options);
}

}  // namespace adf::bake
