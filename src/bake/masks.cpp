#include "adf/bake/masks.h"

#include <cmath>
#include <string>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::bake {
namespace {

void require_threshold(float value, float max, const char* field, const char* metric) {
  if (!(value > 0.0f && value <= max))
    throw_input_error("MaskThresholds", field,
                      std::string("expected a threshold in (0, ") + std::to_string(max) + "] for " + metric +
                          ", got " + std::to_string(value));
}

}  // namespace

void MaskThresholds::check() const {
  require_threshold(occ, 1.0f, "occ", "AO_occ (a probability)");
  require_threshold(ssim, 2.0f, "ssim", "M_ssim = 1 - SSIM");
  require_threshold(conf, 1.0f, "conf", "M_conf");
  require_threshold(dc, 1.0f, "dc", "M_dc");
}

float confidence(float t_low, float t_high) {
  const float sum = t_high + t_low;
  if (!std::isfinite(t_low) || !std::isfinite(t_high) || !(sum > 0.0f)) return 1.0f;
  return (t_high - t_low) / sum;
}

float depth_consistency(float depth_z_j, float depth_z_i) {
  const float sum = depth_z_j + depth_z_i;
  if (!std::isfinite(depth_z_j) || !std::isfinite(depth_z_i) || !(sum > 0.0f)) return 1.0f;
  return std::fabs(depth_z_j - depth_z_i) / sum;
}

void confidence_map(std::span<const float> t_low, std::span<const float> t_high, std::span<float> m_conf) {
  ADF_CHECK(t_low.size() == t_high.size() && t_low.size() == m_conf.size(), "confidence map sizes differ");
  for (std::size_t i = 0; i < m_conf.size(); ++i) m_conf[i] = confidence(t_low[i], t_high[i]);
}

void depth_consistency_map(std::span<const float> depth_z_j, std::span<const float> depth_z_i,
                           std::span<float> m_dc) {
  ADF_CHECK(depth_z_j.size() == depth_z_i.size() && depth_z_j.size() == m_dc.size(),
            "depth consistency map sizes differ");
  for (std::size_t i = 0; i < m_dc.size(); ++i) m_dc[i] = depth_consistency(depth_z_j[i], depth_z_i[i]);
}

MaskResult combine_masks(std::size_t num_pixels, const MaskInputs& in, const MaskThresholds& th) {
  th.check();
  auto check_size = [&](std::size_t size, const char* name) {
    ADF_CHECK(size == 0 || size == num_pixels, std::string("mask input ") + name + " has the wrong size");
  };
  check_size(in.ao_occ.size(), "ao_occ");
  check_size(in.m_ssim.size(), "m_ssim");
  check_size(in.m_conf.size(), "m_conf");
  check_size(in.m_dc.size(), "m_dc");
  check_size(in.in_frame.size(), "in_frame");

  MaskResult out;
  out.valid.assign(num_pixels, 0);
  out.rejected.assign(num_pixels, 0);
  // Comparisons are written as !(m < th) so that NaN fails.
  for (std::size_t i = 0; i < num_pixels; ++i) {
    std::uint8_t reasons = 0;
    if (!in.ao_occ.empty() && !(in.ao_occ[i] < th.occ)) reasons |= kRejectOccluded;
    if (!in.m_ssim.empty() && !(in.m_ssim[i] < th.ssim)) reasons |= kRejectSsim;
    if (!in.m_conf.empty() && !(in.m_conf[i] < th.conf)) reasons |= kRejectConfidence;
    if (!in.m_dc.empty() && !(in.m_dc[i] < th.dc)) reasons |= kRejectDepthConsistency;
    if (!in.in_frame.empty() && in.in_frame[i] == 0) reasons |= kRejectOutOfFrame;
    out.rejected[i] = reasons;
    out.valid[i] = reasons == 0 ? 1 : 0;
    out.num_valid += reasons == 0;
    for (int b = 0; b < 5; ++b) out.num_rejected_by[b] += (reasons >> b) & 1u;
  }
  return out;
}

}  // namespace adf::bake
