#include "adf/bake/masks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::bake {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

void MaskThresholds::check() const {
  for (const MaskSpec& spec : kMasks) {
    const float th = (*this)[spec.mask];
    if (!(th > 0.0f && th <= spec.max_threshold))
      throw_input_error("MaskThresholds", std::string(spec.key) + " (" + std::string(spec.flag) + ")",
                        "expected a threshold in (0, " + number(static_cast<double>(spec.max_threshold)) + "] for " +
                            std::string(spec.label) + ", got " + number(static_cast<double>(th)));
  }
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
  for (const MaskSpec& spec : kMasks) check_size(in.metrics[static_cast<int>(spec.mask)].size(), spec.label.data());
  check_size(in.in_frame.size(), "in_frame");

  MaskResult out;
  out.valid.assign(num_pixels, 0);
  out.rejected.assign(num_pixels, 0);
  // mask_keeps compares so that NaN fails.
  for (std::size_t i = 0; i < num_pixels; ++i) {
    std::uint8_t reasons = 0;
    for (int k = 0; k < kNumMasks; ++k) {
      const std::span<const float>& metric = in.metrics[k];
      if (!metric.empty() && !mask_keeps(kMasks[k], metric[i], th.value[k])) {
        reasons |= mask_bit(mask_at(k));
        ++out.num_rejected_by[k];
      }
    }
    if (!in.in_frame.empty() && in.in_frame[i] == 0) {
      reasons |= kRejectOutOfFrame;
      ++out.num_out_of_frame;
    }
    out.rejected[i] = reasons;
    out.valid[i] = reasons == 0 ? 1 : 0;
    out.num_valid += reasons == 0;
  }
  return out;
}

}  // namespace adf::bake
