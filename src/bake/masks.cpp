#include "adf/bake/masks.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  require_threshold(mb, kMaxMotionBoundaryPx, "mb", "M_mb (px)");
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

void motion_boundary_map(int width, int height, std::span<const float> flow_uv,
                         std::span<const std::uint8_t> has_flow, std::span<float> m_mb) {
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  ADF_CHECK(width >= 0 && height >= 0 && flow_uv.size() == 2 * n && has_flow.size() == n && m_mb.size() == n,
            "motion boundary map sizes differ");
  constexpr float kInf = std::numeric_limits<float>::infinity();
  parallel_for(0, height, 16, [&](std::int64_t y) {
    for (int x = 0; x < width; ++x) {
      const std::size_t p =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      if (!has_flow[p]) {
        m_mb[p] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      float jump_sq = 0.0f;
      const auto neighbour = [&](std::size_t q) {
        if (!has_flow[q]) {
          jump_sq = kInf;
          return;
        }
        const float du = flow_uv[2 * q] - flow_uv[2 * p], dv = flow_uv[2 * q + 1] - flow_uv[2 * p + 1];
        jump_sq = std::max(jump_sq, du * du + dv * dv);
      };
      if (x > 0) neighbour(p - 1);
      if (x + 1 < width) neighbour(p + 1);
      if (y > 0) neighbour(p - static_cast<std::size_t>(width));
      if (y + 1 < height) neighbour(p + static_cast<std::size_t>(width));
      m_mb[p] = std::sqrt(jump_sq);
    }
  });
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
  check_size(in.m_mb.size(), "m_mb");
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
    if (!in.m_mb.empty() && !(in.m_mb[i] < th.mb)) reasons |= kRejectMotionBoundary;
    out.rejected[i] = reasons;
    out.valid[i] = reasons == 0 ? 1 : 0;
    out.num_valid += reasons == 0;
    for (int b = 0; b < 6; ++b) out.num_rejected_by[b] += (reasons >> b) & 1u;
  }
  return out;
}

}  // namespace adf::bake
