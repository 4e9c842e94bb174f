#include "adf/bake/pose_pairs.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/random.h"
#include "adf/core/rays.h"
#include "adf/field/field_renderer.h"

namespace adf::bake {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

double uniform(Pcg32& rng, double lo, double hi) { return lo + (hi - lo) * rng.next_double(); }

Eigen::Vector3d random_unit(Pcg32& rng) {
  const double z = uniform(rng, -1.0, 1.0), phi = uniform(rng, 0.0, 2.0 * M_PI);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Eigen::Vector3d random_in_ball(Pcg32& rng, double radius) {
  const Eigen::Vector3d d = random_unit(rng);
  return d * radius * std::cbrt(rng.next_double());
}

// cam_from_world (input frame) of a camera given in the working frame.
Rigid3d to_input(const field::RenderModel& model, const Rigid3d& cam_from_work) {
  return model.work_from_world().inverse().transform_cam_from(cam_from_work);
}

Rigid3d to_work(const field::RenderModel& model, const Rigid3d& cam_from_world) {
  return model.work_from_world().transform_cam_from(cam_from_world);
}

Eigen::Matrix4d read_matrix(const nlohmann::json& j, const std::string& file, const std::string& field) {
  if (!j.is_array() || j.size() != 4) throw_input_error(file, field, "expected a 4x4 array of numbers");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4)
      throw_input_error(file, field + "[" + std::to_string(r) + ']', "expected 4 numbers");
    for (int c = 0; c < 4; ++c) {
      if (!j[r][c].is_number())
        throw_input_error(file, field + "[" + std::to_string(r) + "][" + std::to_string(c) + "]", "expected a number");
      m(r, c) = j[r][c].get<double>();
    }
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  if ((rot * rot.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 || rot.determinant() < 0.0 ||
      m.row(3).transpose() != Eigen::Vector4d(0, 0, 0, 1))
    throw_input_error(file, field, "expected a rigid transform (orthonormal rotation, last row 0 0 0 1)");
  return m;
}

}  // namespace

void PosePairOptions::check() const {
  auto require = [](bool ok, const char* name, const char* what) {
    if (!ok) throw_input_error("bake options", name, what);
  };
  require(position_jitter >= 0.0, "position_jitter", "expected >= 0");
  require(look_jitter_deg >= 0.0 && look_jitter_deg < 90.0, "look_jitter_deg", "expected in [0, 90)");
  require(roll_deg >= 0.0 && roll_deg <= 180.0, "roll_deg", "expected in [0, 180]");
  require(min_rotation_deg >= 0.0 && max_rotation_deg >= min_rotation_deg && max_rotation_deg <= 90.0,
          "rotation_deg", "expected 0 <= min <= max <= 90");
  require(min_translation >= 0.0 && max_translation >= min_translation, "translation", "expected 0 <= min <= max");
  require(min_overlap >= 0.0 && min_overlap <= 1.0, "min_overlap", "expected in [0, 1]");
  require(max_attempts >= 1, "max_attempts", "expected >= 1");
  require(overlap_grid >= 2 && overlap_grid <= 256, "overlap_grid", "expected in [2, 256]");
}

double estimate_overlap(const field::RenderModel& model, const Camera& camera,
                        const Rigid3d& cam_from_world_i, const Rigid3d& cam_from_world_j, int grid) {
  const RayGenerator gen(camera, cam_from_world_i, model.work_from_world());
  std::vector<Ray> rays;
  rays.reserve(static_cast<size_t>(grid) * grid);
  for (int gy = 0; gy < grid; ++gy)
    for (int gx = 0; gx < grid; ++gx)
      rays.push_back(gen.ray((gx + 0.5) * camera.width / grid, (gy + 0.5) * camera.height / grid));
  std::vector<field::RenderedRay> out;
  field::render_rays(model, rays, out);
  const Rigid3d cam_j_from_work = to_work(model, cam_from_world_j);
  int inside = 0;
  for (size_t r = 0; r < rays.size(); ++r) {
    if (!std::isfinite(out[r].t_mid)) continue;
    const Eigen::Vector3d x_work = (rays[r].origin + out[r].t_mid * rays[r].dir).cast<double>();
    const Eigen::Vector3d x_cam = cam_j_from_work * x_work;
    if (x_cam.z() <= 0.0) continue;
    const Eigen::Vector2d p = camera.project(x_cam);
    if (p.x() >= 0.0 && p.y() >= 0.0 && p.x() < camera.width && p.y() < camera.height) ++inside;
  }
  return static_cast<double>(inside) / static_cast<double>(rays.size());
}

PosePair sample_pose_pair(const field::RenderModel& model, const Camera& camera, std::uint64_t seed,
                          std::uint64_t index, const PosePairOptions& options) {
  options.check();
  const std::vector<field::ModelView>& views = model.model().views;
  ADF_CHECK(!views.empty(), "the model has no training views");
  Pcg32 rng(seed, index);
  PosePair best;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    const int view = static_cast<int>(rng.next_below(static_cast<std::uint32_t>(views.size())));
    const Rigid3d view_from_work = to_work(model, views[view].cam_from_world);
    const Rigid3d work_from_view = view_from_work.inverse();
    const Eigen::Vector3d centre = work_from_view.translation + random_in_ball(rng, options.position_jitter);
    // Look at the origin (or along the view's axis when the centre sits on it), tilted.
    Eigen::Vector3d z = centre.norm() > 1e-9 ? Eigen::Vector3d(-centre.normalized())
                                             : Eigen::Vector3d(work_from_view.rotation.col(2));
    const double tilt = options.look_jitter_deg * kDegToRad * std::sqrt(rng.next_double());
    const Eigen::Vector3d tilt_axis = z.cross(random_unit(rng));
    if (tilt_axis.norm() > 1e-9) z = Eigen::AngleAxisd(tilt, tilt_axis.normalized()) * z;
    Eigen::Vector3d down = work_from_view.rotation.col(1);
    if (std::abs(down.dot(z)) > 0.999) down = work_from_view.rotation.col(0).cross(z);
    Eigen::Vector3d x = down.cross(z).normalized();
    Eigen::Vector3d y = z.cross(x);
    const double roll = uniform(rng, -options.roll_deg, options.roll_deg) * kDegToRad;
    const Eigen::AngleAxisd roll_rot(roll, z);
    x = roll_rot * x, y = roll_rot * y;
    Rigid3d work_from_cam_i;
    work_from_cam_i.rotation.col(0) = x, work_from_cam_i.rotation.col(1) = y, work_from_cam_i.rotation.col(2) = z;
    work_from_cam_i.translation = centre;

    const double angle = uniform(rng, options.min_rotation_deg, options.max_rotation_deg) * kDegToRad;
    const Eigen::Matrix3d delta = Eigen::AngleAxisd(angle, random_unit(rng)).toRotationMatrix();
    const Eigen::Vector3d offset = random_unit(rng) * uniform(rng, options.min_translation, options.max_translation);
    Rigid3d work_from_cam_j;
    work_from_cam_j.rotation = delta * work_from_cam_i.rotation;
    work_from_cam_j.translation = centre + offset;

    PosePair pair;
    pair.cam_from_world_i = to_input(model, work_from_cam_i.inverse());
    pair.cam_from_world_j = to_input(model, work_from_cam_j.inverse());
    pair.source_view = view;
    pair.overlap = estimate_overlap(model, camera, pair.cam_from_world_i, pair.cam_from_world_j, options.overlap_grid);
    if (pair.overlap > best.overlap) best = pair;
    if (pair.overlap >= options.min_overlap) break;
  }
  return best;
}

std::vector<PosePair> read_pairs_file(const std::filesystem::path& path, const field::Model& model) {
  const std::string file = path.string();
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for a number that overflows
    throw_input_error(file, "(document)", std::string("invalid JSON: ") + e.what());
  }
  if (!root.is_array() || root.empty()) throw_input_error(file, "(document)", "expected a non-empty array of pairs");
  std::vector<PosePair> pairs;
  const auto n_views = static_cast<std::int64_t>(model.views.size());
  for (size_t k = 0; k < root.size(); ++k) {
    const nlohmann::json& e = root[k];
    std::string where = "[";
    where += std::to_string(k);
    where += ']';
    if (!e.is_object()) throw_input_error(file, where, "expected an object");
    PosePair pair;
    if (e.contains("i") || e.contains("j")) {
      for (const char* key : {"i", "j"}) {
        if (!e.contains(key) || !e[key].is_number_integer() || e[key].get<std::int64_t>() < 0 ||
            e[key].get<std::int64_t>() >= n_views)
          throw_input_error(file, where + "." + key,
                            "expected a training-view index in [0, " + std::to_string(n_views) + ")");
      }
      pair.source_view = e["i"].get<int>();
      pair.view_j = e["j"].get<int>();
      pair.cam_from_world_i = model.views[pair.source_view].cam_from_world;
      pair.cam_from_world_j = model.views[pair.view_j].cam_from_world;
    } else if (e.contains("cam_from_world_i") && e.contains("cam_from_world_j")) {
      pair.cam_from_world_i = Rigid3d::from_matrix(read_matrix(e["cam_from_world_i"], file, where + ".cam_from_world_i"));
      pair.cam_from_world_j = Rigid3d::from_matrix(read_matrix(e["cam_from_world_j"], file, where + ".cam_from_world_j"));
    } else {
      throw_input_error(file, where, "expected {\"i\", \"j\"} view indices or {\"cam_from_world_i\", \"cam_from_world_j\"}");
    }
    pairs.push_back(pair);
  }
  return pairs;
}

}  // namespace adf::bake
