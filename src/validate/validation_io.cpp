#include "adf/validate/validation_io.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/image.h"

namespace adf::validate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double number_of(const json& j) { return j.is_null() ? kNaN : j.get<double>(); }

std::string pair_id(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

json metrics_json(const ValidationMetrics& m) {
  return {{"warp_error", number(m.warp_error)},
          {"warp_error_zero_flow", number(m.warp_error_zero_flow)},
          {"warp_error_classical", number(m.warp_error_classical)},
          {"warp_error_ratio", number(m.warp_error_ratio)},
          {"ssim_error", number(m.ssim_error)},
          {"ssim_error_zero_flow", number(m.ssim_error_zero_flow)},
          {"ssim_error_classical", number(m.ssim_error_classical)},
          {"label_vs_classical_median_px", number(m.label_vs_classical_median_px)},
          {"consistent_fraction", number(m.consistent_fraction)},
          {"motion_median_px", number(m.motion_median_px)},
          {"motion_p10_px", number(m.motion_p10_px)},
          {"motion_p90_px", number(m.motion_p90_px)},
          {"psnr", number(m.psnr)},
          {"valid_fraction", number(m.valid_fraction)},
          {"evaluated_fraction", number(m.evaluated_fraction)},
          {"pixels", m.pixels},
          {"valid_pixels", m.valid},
          {"evaluated_pixels", m.evaluated}};
}

ValidationMetrics metrics_from_json(const json& j) {
  ValidationMetrics m;
  m.warp_error = number_of(j.at("warp_error"));
  m.warp_error_zero_flow = number_of(j.at("warp_error_zero_flow"));
  m.warp_error_classical = number_of(j.at("warp_error_classical"));
  m.warp_error_ratio = number_of(j.at("warp_error_ratio"));
  m.ssim_error = number_of(j.at("ssim_error"));
  m.ssim_error_zero_flow = number_of(j.at("ssim_error_zero_flow"));
  m.ssim_error_classical = number_of(j.at("ssim_error_classical"));
  m.label_vs_classical_median_px = number_of(j.at("label_vs_classical_median_px"));
  m.consistent_fraction = number_of(j.at("consistent_fraction"));
  m.motion_median_px = number_of(j.at("motion_median_px"));
  m.motion_p10_px = number_of(j.at("motion_p10_px"));
  m.motion_p90_px = number_of(j.at("motion_p90_px"));
  m.psnr = number_of(j.at("psnr"));
  m.valid_fraction = number_of(j.at("valid_fraction"));
  m.evaluated_fraction = number_of(j.at("evaluated_fraction"));
  m.pixels = j.at("pixels").get<std::size_t>();
  m.valid = j.at("valid_pixels").get<std::size_t>();
  m.evaluated = j.at("evaluated_pixels").get<std::size_t>();
  return m;
}

json files_json(const PairImageFiles& f) {
  return {{"real_i", f.real_i}, {"render_i", f.render_i}, {"real_j_warped", f.real_j_warped},
          {"error", f.error},   {"valid", f.valid}};
}

}  // namespace

fs::path validation_json_path(const fs::path& dir) { return dir / "validation.json"; }

PairImageFiles pair_image_files(int pair_index) {
  const std::string id = pair_id(pair_index);
  return {id + "/real_i.png", id + "/render_i.png", id + "/real_j_warped.png", id + "/error.png", id + "/valid.png"};
}

std::string validation_json_text(const ValidationReport& r) {
  const ValidationOptions& o = r.options;
  const bake::MaskThresholds& th = o.bake.thresholds;
  json j;
  j["format"] = {{"name", kValidationFormatName}, {"version", kValidationFormatVersion}};
  j["model"] = r.model;
  j["scene"] = r.scene;
  j["renderer"] = r.renderer;
  j["mlp_precision"] = r.mlp_precision;
  j["occupancy_refine"] = o.occupancy_refine;
  j["width"] = o.width;
  j["height"] = o.height;
  j["thresholds"] = {{"ao_margin_frac", o.bake.ao_margin_frac},
                     {"fb_alpha", o.classical.fb_alpha},
                     {"fb_beta_px2", o.classical.fb_beta_px2}};
  for (const bake::MaskSpec& spec : bake::kMasks) j["thresholds"][std::string(spec.key)] = th[spec.mask];
  j["classical_flow"] = {{"method", "OpenCV DIS"}, {"preset", o.classical.preset}, {"finest_scale", o.classical.finest_scale}};
  j["seconds"] = r.seconds;
  j["overall"] = metrics_json(r.overall);
  j["overall"]["pairs"] = r.pairs.size();
  j["pairs"] = json::array();
  for (const PairValidation& p : r.pairs) {
    json e = metrics_json(p.metrics);
    e["index"] = p.index;
    e["view_i"] = p.view_i;
    e["view_j"] = p.view_j;
    e["name_i"] = p.name_i;
    e["name_j"] = p.name_j;
    e["photo_i"] = p.photo_i.string();
    e["photo_j"] = p.photo_j.string();
    e["consecutive"] = p.consecutive;
    e["estimated_motion_px"] = p.estimated_motion_px;
    e["baseline"] = p.baseline;
    e["width"] = p.width;
    e["height"] = p.height;
    e["images"] = files_json(pair_image_files(p.index));
    j["pairs"].push_back(std::move(e));
  }
  return j.dump(2) + "\n";
}

void write_validation(const fs::path& dir, const ValidationReport& report) {
  for (const PairValidation& p : report.pairs) {
    const PairImageFiles f = pair_image_files(p.index);
    fs::create_directories(dir / fs::path(f.real_i).parent_path());
    write_png(dir / f.real_i, p.images.real_i);
    write_png(dir / f.render_i, p.images.render_i);
    write_png(dir / f.real_j_warped, p.images.real_j_warped);
    write_png(dir / f.error, p.images.error);
    write_png(dir / f.valid, p.images.valid);
  }
  write_text_atomically(validation_json_path(dir), validation_json_text(report));
}

ValidationReport read_validation(const fs::path& json_file) {
  const std::string where = json_file.string();
  const json j = json::parse(read_text_file(json_file), nullptr, false);
  if (j.is_discarded()) throw_input_error(where, "", "malformed JSON");
  ValidationReport r;
  try {
    if (j.at("format").at("name").get<std::string>() != kValidationFormatName)
      throw_input_error(where, "format.name", std::string("expected ") + kValidationFormatName);
    const int version = j.at("format").at("version").get<int>();
    if (version != kValidationFormatVersion)
      throw_input_error(where, "format.version",
                        "expected " + std::to_string(kValidationFormatVersion) + ", got " + std::to_string(version));
    r.model = j.at("model").get<std::string>();
    r.scene = j.at("scene").get<std::string>();
    r.renderer = j.at("renderer").get<std::string>();
    r.mlp_precision = j.at("mlp_precision").get<std::string>();
    r.options.occupancy_refine = j.at("occupancy_refine").get<int>();
    r.options.width = j.at("width").get<int>();
    r.options.height = j.at("height").get<int>();
    const json& th = j.at("thresholds");
    for (const bake::MaskSpec& spec : bake::kMasks)
      r.options.bake.thresholds[spec.mask] = th.at(std::string(spec.key)).get<float>();
    r.options.bake.ao_margin_frac = th.at("ao_margin_frac").get<double>();
    r.options.classical.fb_alpha = th.at("fb_alpha").get<double>();
    r.options.classical.fb_beta_px2 = th.at("fb_beta_px2").get<double>();
    r.options.classical.preset = j.at("classical_flow").at("preset").get<int>();
    r.options.classical.finest_scale = j.at("classical_flow").at("finest_scale").get<int>();
    r.seconds = j.at("seconds").get<double>();
    r.overall = metrics_from_json(j.at("overall"));
    int k = 0;
    for (const json& e : j.at("pairs")) {
      PairValidation p;
      try {
        p.metrics = metrics_from_json(e);
        p.index = e.at("index").get<int>();
        p.view_i = e.at("view_i").get<int>();
        p.view_j = e.at("view_j").get<int>();
        p.name_i = e.at("name_i").get<std::string>();
        p.name_j = e.at("name_j").get<std::string>();
        p.photo_i = e.at("photo_i").get<std::string>();
        p.photo_j = e.at("photo_j").get<std::string>();
        p.consecutive = e.at("consecutive").get<bool>();
        p.estimated_motion_px = e.at("estimated_motion_px").get<double>();
        p.baseline = e.at("baseline").get<double>();
        p.width = e.at("width").get<int>();
        p.height = e.at("height").get<int>();
      } catch (const json::exception& ex) {
        throw_input_error(where, "pairs[" + std::to_string(k) + "]", std::string("malformed entry (") + ex.what() + ")");
      }
      if (p.index < 0 || p.index > 999999)
        throw_input_error(where, "pairs[" + std::to_string(k) + "].index", "expected 0..999999");
      r.pairs.push_back(std::move(p));
      ++k;
    }
  } catch (const json::exception& ex) {
    throw_input_error(where, "", std::string("malformed validation file (") + ex.what() + ")");
  }
  return r;
}

}  // namespace adf::validate
