#include "adf/validate/pair_validation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "adf/bake/ssim.h"
#include "adf/bake/warp.h"
#include "adf/core/error.h"
#include "adf/core/undistort.h"

namespace adf::validate {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Photo j covers the point (x + 0.5 + u, y + 0.5 + v) of frame j (nearest pixel).
bool covered_at(std::span<const std::uint8_t> inside_j, int wj, int hj, double px, double py) {
  if (!(px >= 0.0 && py >= 0.0 && px < wj && py < hj)) return false;
  return inside_j[static_cast<size_t>(py) * wj + static_cast<size_t>(px)] != 0;
}

// I_i' by `flow`, with I_i's value where the warp has no sample (so SSIM windows stay calm).
struct Warped {
  ImageF image;                     // for SSIM
  std::vector<std::uint8_t> valid;  // sampled inside frame j
};

Warped warp_filled(const ImageF& real_i, const ImageF& real_j, const bake::FlowField& flow) {
  bake::WarpResult w = bake::warp_bilinear(real_j, flow);
  for (size_t p = 0; p < w.valid.size(); ++p)
    if (!w.valid[p])
      for (int c = 0; c < 3; ++c) w.image.data[p * 3 + c] = real_i.data[p * 3 + c];
  return {std::move(w.image), std::move(w.valid)};
}

double abs_diff_255(const ImageF& a, const ImageF& b, size_t p) {
  double s = 0.0;
  for (int c = 0; c < 3; ++c) s += std::abs(static_cast<double>(a.data[p * 3 + c]) - static_cast<double>(b.data[p * 3 + c]));
  return s * (255.0 / 3.0);
}

// The element of rank floor(q n) (q = 0.5: the upper median of an even count).
double quantile_of(std::vector<float> v, double q) {
  if (v.empty()) return kNaN;
  const auto k = v.begin() + static_cast<std::ptrdiff_t>(std::min(v.size() - 1, static_cast<size_t>(q * v.size())));
  std::nth_element(v.begin(), k, v.end());
  return *k;
}

double ratio(double a, double b) { return b > 0.0 ? a / b : kNaN; }

}  // namespace

void ValidationSums::add(const ValidationSums& o) {
  pixels += o.pixels, valid += o.valid, evaluated += o.evaluated;
  warp += o.warp, warp_zero += o.warp_zero, warp_classical += o.warp_classical;
  ssim += o.ssim, ssim_zero += o.ssim_zero, ssim_classical += o.ssim_classical;
  label_vs_classical_px.insert(label_vs_classical_px.end(), o.label_vs_classical_px.begin(),
                               o.label_vs_classical_px.end());
  motion_px.insert(motion_px.end(), o.motion_px.begin(), o.motion_px.end());
  render_sse += o.render_sse, render_samples += o.render_samples;
}

ValidationMetrics metrics_from_sums(const ValidationSums& s) {
  ValidationMetrics m;
  const double e = static_cast<double>(s.evaluated);
  const auto mean = [&](double sum) { return s.evaluated > 0 ? sum / e : kNaN; };
  m.warp_error = mean(s.warp), m.warp_error_zero_flow = mean(s.warp_zero), m.warp_error_classical = mean(s.warp_classical);
  m.ssim_error = mean(s.ssim), m.ssim_error_zero_flow = mean(s.ssim_zero), m.ssim_error_classical = mean(s.ssim_classical);
  m.warp_error_ratio = ratio(m.warp_error, m.warp_error_classical);
  m.label_vs_classical_median_px = quantile_of(s.label_vs_classical_px, 0.5);
  m.consistent_fraction = s.evaluated > 0 ? static_cast<double>(s.label_vs_classical_px.size()) / e : kNaN;
  m.motion_median_px = quantile_of(s.motion_px, 0.5);
  m.motion_p10_px = quantile_of(s.motion_px, 0.1);
  m.motion_p90_px = quantile_of(s.motion_px, 0.9);
  const double mse = s.render_samples > 0 ? s.render_sse / static_cast<double>(s.render_samples) : kNaN;
  m.psnr = mse > 0.0 ? -10.0 * std::log10(mse) : (mse == 0.0 ? 99.0 : kNaN);
  m.valid_fraction = s.pixels > 0 ? static_cast<double>(s.valid) / static_cast<double>(s.pixels) : kNaN;
  m.evaluated_fraction = s.pixels > 0 ? e / static_cast<double>(s.pixels) : kNaN;
  m.pixels = s.pixels, m.valid = s.valid, m.evaluated = s.evaluated;
  return m;
}

PairScore score_pair(const PairInputs& in) {
  ADF_CHECK(in.real_i && in.real_j && in.render_i && in.labels && in.classical, "score_pair inputs");
  const ImageF& ri = *in.real_i;
  const ImageF& rj = *in.real_j;
  const bake::FlowField& labels = *in.labels;
  const bake::FlowField& classical = in.classical->forward;
  const int w = ri.width, h = ri.height;
  const size_t n = static_cast<size_t>(w) * h;
  if (ri.channels != 3 || rj.channels != 3 || labels.width != w || labels.height != h || !labels.has_valid() ||
      classical.width != w || classical.height != h || in.render_i->width != w || in.render_i->height != h ||
      in.inside_i.size() != n || in.inside_j.size() != static_cast<size_t>(rj.width) * rj.height ||
      in.classical->consistent.size() != n)
    throw_input_error("adf validate", "pair", "the photos, labels, classical flow and render disagree in size");

  const Warped by_label = warp_filled(ri, rj, labels);
  const Warped by_classical = warp_filled(ri, rj, classical);
  const Warped by_zero = warp_filled(ri, rj, bake::FlowField(w, h, false));
  const ImageF ssim_label = bake::ssim(ri, by_label.image).map;
  const ImageF ssim_classical = bake::ssim(ri, by_classical.image).map;
  const ImageF ssim_zero = bake::ssim(ri, by_zero.image).map;

  PairScore out;
  ValidationSums& s = out.sums;
  s.pixels = n;
  std::vector<std::uint8_t> evaluated(n, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      if (!labels.valid[p]) continue;
      ++s.valid;
      const double cx = x + 0.5, cy = y + 0.5;
      const double lu = labels.uv[2 * p], lv = labels.uv[2 * p + 1];
      const double ku = classical.uv[2 * p], kv = classical.uv[2 * p + 1];
      if (!in.inside_i[p] || !classical.valid[p] || !by_label.valid[p] || !by_classical.valid[p] ||
          !by_zero.valid[p] || !covered_at(in.inside_j, rj.width, rj.height, cx + lu, cy + lv) ||
          !covered_at(in.inside_j, rj.width, rj.height, cx + ku, cy + kv) ||
          !covered_at(in.inside_j, rj.width, rj.height, cx, cy))
        continue;
      evaluated[p] = 1;
      ++s.evaluated;
      s.warp += abs_diff_255(ri, by_label.image, p);
      s.warp_classical += abs_diff_255(ri, by_classical.image, p);
      s.warp_zero += abs_diff_255(ri, by_zero.image, p);
      s.ssim += 1.0 - static_cast<double>(ssim_label.data[p]);
      s.ssim_classical += 1.0 - static_cast<double>(ssim_classical.data[p]);
      s.ssim_zero += 1.0 - static_cast<double>(ssim_zero.data[p]);
      s.motion_px.push_back(static_cast<float>(std::hypot(lu, lv)));
      if (in.classical->consistent[p]) s.label_vs_classical_px.push_back(static_cast<float>(std::hypot(lu - ku, lv - kv)));
    }
  for (size_t p = 0; p < n; ++p) {
    if (!in.inside_i[p]) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = in.render_i->rgb[p * 3 + c] / 255.0 - static_cast<double>(ri.data[p * 3 + c]);
      s.render_sse += d * d;
    }
    s.render_samples += 3;
  }

  PairImages& im = out.images;
  im.real_i = to_image8(ri);
  ImageF warped = by_label.image;
  for (size_t p = 0; p < n; ++p)
    if (!by_label.valid[p]) std::fill_n(warped.data.begin() + static_cast<std::ptrdiff_t>(p * 3), 3, 0.0f);
  im.real_j_warped = to_image8(warped);
  im.error = Image8(w, h);
  im.valid = Image8(w, h);
  for (size_t p = 0; p < n; ++p) {
    std::uint8_t* e = im.error.rgb.data() + p * 3;
    if (evaluated[p]) {
      const auto g = static_cast<std::uint8_t>(std::min(255.0, std::round(4.0 * abs_diff_255(ri, by_label.image, p))));
      e[0] = e[1] = e[2] = g;
    } else {
      e[0] = 64, e[1] = 0, e[2] = 0;
    }
    std::fill_n(im.valid.rgb.data() + p * 3, 3, labels.valid[p] ? std::uint8_t{255} : std::uint8_t{0});
  }
  return out;
}

}  // namespace adf::validate
