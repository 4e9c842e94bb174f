// MODEL/model.adf: the checkpoint container (checkpoint_file.h) with a JSON header holding the
// configuration, normalisation and cameras, and blobs for the parameters and occupancy grid.
#include <nlohmann/json.hpp>

#include "adf/core/error.h"
#include "adf/field/checkpoint_file.h"
#include "adf/field/model.h"

namespace adf::field {
namespace {

using nlohmann::json;

json matrix_json(const Eigen::Matrix4d& m) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

Eigen::Matrix4d matrix_from_json(const json& j) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = j.at(static_cast<size_t>(r)).at(static_cast<size_t>(c)).get<double>();
  return m;
}

json config_json(const FieldConfig& c) {
  return {{"n_levels", c.n_levels},
          {"n_features_per_level", c.n_features_per_level},
          {"log2_hashmap_size", c.log2_hashmap_size},
          {"grid_hash", c.hash == GridHash::AddX ? "add_x" : "xor"},
          {"base_resolution", c.base_resolution},
          {"finest_resolution_base", c.finest_resolution_base},
          {"scene_scale", c.scene_scale},
          {"density_hidden_width", c.density_hidden_width},
          {"density_hidden_layers", c.density_hidden_layers},
          {"geo_feature_dims", c.geo_feature_dims},
          {"color_hidden_width", c.color_hidden_width},
          {"color_hidden_layers", c.color_hidden_layers},
          {"sh_degree", c.sh_degree},
          {"seed", c.seed}};
}

FieldConfig config_from_json(const json& j, const std::string& where) {
  FieldConfig c;
  c.n_levels = j.at("n_levels");
  c.n_features_per_level = j.at("n_features_per_level");
  c.log2_hashmap_size = j.at("log2_hashmap_size");
  // Checkpoints from before GridHash::AddX have no "grid_hash": they were trained with Xor.
  const std::string hash = j.value("grid_hash", "xor");
  if (hash != "xor" && hash != "add_x")
    throw_input_error(where, "field.grid_hash", "expected xor or add_x, got " + hash);
  c.hash = hash == "add_x" ? GridHash::AddX : GridHash::Xor;
  c.base_resolution = j.at("base_resolution");
  c.finest_resolution_base = j.at("finest_resolution_base");
  c.scene_scale = j.at("scene_scale");
  c.density_hidden_width = j.at("density_hidden_width");
  c.density_hidden_layers = j.at("density_hidden_layers");
  c.geo_feature_dims = j.at("geo_feature_dims");
  c.color_hidden_width = j.at("color_hidden_width");
  c.color_hidden_layers = j.at("color_hidden_layers");
  c.sh_degree = j.at("sh_degree");
  c.seed = j.at("seed");
  return c;
}

json spacing_json(const SampleSpacing& s) {
  return {{"dt_min", s.dt_min}, {"cone_angle", s.cone_angle}, {"contracted_dt", s.contracted_dt}, {"dt_max", s.dt_max}};
}

SampleSpacing spacing_from_json(const json& j) {
  SampleSpacing s;
  s.dt_min = j.at("dt_min");
  s.cone_angle = j.at("cone_angle");
  s.contracted_dt = j.at("contracted_dt");
  s.dt_max = j.at("dt_max");
  return s;
}

json occupancy_json(const OccupancyGridOptions& o) {
  return {{"resolution", o.resolution},         {"decay", o.decay},
          {"density_threshold", o.density_threshold}, {"mean_fraction", o.mean_fraction},
          {"warmup_updates", o.warmup_updates}, {"random_cell_fraction", o.random_cell_fraction},
          {"batch_size", o.batch_size},         {"seed", o.seed},
          {"spacing", spacing_json(o.spacing)}};
}

OccupancyGridOptions occupancy_from_json(const json& j) {
  OccupancyGridOptions o;
  o.resolution = j.at("resolution");
  o.decay = j.at("decay");
  o.density_threshold = j.at("density_threshold");
  o.mean_fraction = j.at("mean_fraction");
  o.warmup_updates = j.at("warmup_updates");
  o.random_cell_fraction = j.at("random_cell_fraction");
  o.batch_size = j.at("batch_size");
  o.seed = j.at("seed");
  o.spacing = spacing_from_json(j.at("spacing"));
  return o;
}

json camera_json(const Camera& c) {
  return {{"model", std::string(camera_model_name(c.model))},
          {"width", c.width},
          {"height", c.height},
          {"params", c.colmap_params()}};
}

}  // namespace

std::filesystem::path model_checkpoint_path(const std::filesystem::path& model_dir) {
  return model_dir / "model.adf";
}

void save_model(const std::filesystem::path& model_dir, const Model& model) {
  json h;
  h["format"] = "adf-model";
  h["field"] = config_json(model.field.config());
  h["occupancy"] = occupancy_json(model.occupancy.options());
  h["occupancy_updates"] = model.occupancy.update_count();
  h["march"] = {{"t_near", model.march.t_near},
                {"t_far", model.march.t_far},
                {"max_samples_per_ray", model.march.max_samples_per_ray},
                {"spacing", spacing_json(model.march.spacing)}};
  const Sim3d& n = model.work_from_world;
  h["work_from_world"] = {{"scale", n.scale},
                          {"rotation", {n.rotation(0, 0), n.rotation(0, 1), n.rotation(0, 2), n.rotation(1, 0),
                                        n.rotation(1, 1), n.rotation(1, 2), n.rotation(2, 0), n.rotation(2, 1),
                                        n.rotation(2, 2)}},
                          {"translation", {n.translation.x(), n.translation.y(), n.translation.z()}}};
  h["background"] = {model.background.x(), model.background.y(), model.background.z()};
  h["cameras"] = json::array();
  for (const Camera& c : model.cameras) h["cameras"].push_back(camera_json(c));
  h["views"] = json::array();
  for (const ModelView& v : model.views)
    h["views"].push_back({{"name", v.name},
                          {"camera", v.camera_index},
                          {"holdout", v.holdout},
                          {"cam_from_world", matrix_json(v.cam_from_world.matrix())}});
  h["holdout_pairs"] = json::array();
  for (const HoldoutPair& p : model.holdout_pairs)
    h["holdout_pairs"].push_back({{"i", p.i}, {"j", p.j}, {"consecutive", p.consecutive}, {"motion_px", p.motion_px}});
  h["scene_source"] = model.scene_source;
  h["downscale"] = model.downscale;
  h["steps"] = model.steps;

  CheckpointFile file;
  file.header_json = h.dump(1);
  const auto params = model.field.params();
  file.add("params", params.data(), params.size_bytes());
  file.add_vector("occupancy", model.occupancy.values());
  std::filesystem::create_directories(model_dir);
  write_checkpoint_file(model_checkpoint_path(model_dir), file);
}

Model load_model(const std::filesystem::path& model_dir) {
  if (!std::filesystem::exists(model_dir)) throw_input_error(model_dir.string(), "", "model folder does not exist");
  const std::filesystem::path path = std::filesystem::is_directory(model_dir) ? model_checkpoint_path(model_dir) : model_dir;
  if (!std::filesystem::exists(path))
    throw_input_error(model_dir.string(), "", "no checkpoint (expected model.adf: was `adf train` run with --out here?)");
  const CheckpointFile file = read_checkpoint_file(path);
  const std::string where = path.string();
  json h;
  try {
    h = json::parse(file.header_json);
    if (h.value("format", "") != "adf-model") throw_input_error(where, "header.format", "expected adf-model");
    Model model(config_from_json(h.at("field"), where), occupancy_from_json(h.at("occupancy")));
    const json& m = h.at("march");
    model.march.t_near = m.at("t_near");
    model.march.t_far = m.at("t_far");
    model.march.max_samples_per_ray = m.at("max_samples_per_ray");
    model.march.spacing = spacing_from_json(m.at("spacing"));
    const json& n = h.at("work_from_world");
    model.work_from_world.scale = n.at("scale");
    for (int i = 0; i < 9; ++i) model.work_from_world.rotation(i / 3, i % 3) = n.at("rotation").at(static_cast<size_t>(i));
    for (int i = 0; i < 3; ++i) model.work_from_world.translation[i] = n.at("translation").at(static_cast<size_t>(i));
    for (int i = 0; i < 3; ++i) model.background[i] = h.at("background").at(static_cast<size_t>(i));
    int ci = 0;
    for (const json& c : h.at("cameras")) {
      const auto cm = camera_model_from_name(c.at("model").get<std::string>());
      if (!cm) throw_input_error(where, "cameras[" + std::to_string(ci) + "].model", "unknown camera model");
      model.cameras.push_back(Camera::from_colmap_params(*cm, c.at("width"), c.at("height"),
                                                         c.at("params").get<std::vector<double>>(),
                                                         where + ": cameras[" + std::to_string(ci) + "]"));
      ++ci;
    }
    for (const json& v : h.at("views")) {
      ModelView mv;
      mv.name = v.at("name");
      mv.camera_index = v.at("camera");
      mv.holdout = v.at("holdout");
      mv.cam_from_world = Rigid3d::from_matrix(matrix_from_json(v.at("cam_from_world")));
      model.views.push_back(mv);
    }
    if (h.contains("holdout_pairs")) {  // models written before hold-out pairs have none
      int pi = 0;
      for (const json& p : h.at("holdout_pairs")) {
        HoldoutPair pair{p.at("i").get<int>(), p.at("j").get<int>(), p.value("consecutive", false),
                         p.value("motion_px", 0.0)};
        const int n_views = static_cast<int>(model.views.size());
        if (pair.i < 0 || pair.i >= n_views || pair.j < 0 || pair.j >= n_views || pair.i == pair.j)
          throw_input_error(where, "holdout_pairs[" + std::to_string(pi) + "]",
                            "expected two different view indices below " + std::to_string(n_views));
        model.holdout_pairs.push_back(pair);
        ++pi;
      }
    }
    model.scene_source = h.at("scene_source");
    model.downscale = h.at("downscale");
    model.steps = h.at("steps");

    file.get_into(where, "params", model.field.params());
    std::vector<float> occupancy;
    file.get_vector(where, "occupancy", occupancy);
    model.occupancy.load(occupancy, h.at("occupancy_updates").get<std::uint64_t>(), where);
    return model;
  } catch (const json::exception& e) {
    throw_input_error(where, "header", std::string("malformed checkpoint header (") + e.what() + ")");
  }
}

}  // namespace adf::field
