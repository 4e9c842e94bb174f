#include "adf/validate/classical_flow.h"

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

#include "adf/core/error.h"
#include "adf/core/parallel.h"

namespace adf::validate {
namespace {

// Rec. 601 luma in 0..255, what DIS works on.
cv::Mat grey8(const ImageF& rgb) {
  cv::Mat out(rgb.height, rgb.width, CV_8UC1);
  for (int y = 0; y < rgb.height; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < rgb.width; ++x) {
      const float* p = rgb.data.data() + (static_cast<size_t>(y) * rgb.width + x) * 3;
      const float l = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
      row[x] = static_cast<std::uint8_t>(std::lround(std::clamp(l, 0.0f, 1.0f) * 255.0f));
    }
  }
  return out;
}

bake::FlowField dis_flow(const cv::Mat& from, const cv::Mat& to, const ClassicalFlowOptions& options) {
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(options.preset);
  if (options.finest_scale >= 0) dis->setFinestScale(options.finest_scale);
  cv::Mat flow;
  dis->calc(from, to, flow);
  ADF_CHECK(flow.type() == CV_32FC2 && flow.rows == from.rows && flow.cols == from.cols, "DIS flow shape");
  bake::FlowField out(from.cols, from.rows, true);
  for (int y = 0; y < from.rows; ++y) {
    const auto* row = flow.ptr<cv::Vec2f>(y);
    for (int x = 0; x < from.cols; ++x) {
      const float u = row[x][0], v = row[x][1];
      out.set(x, y, u, v);
      const double tx = x + 0.5 + static_cast<double>(u), ty = y + 0.5 + static_cast<double>(v);
      out.valid[out.index(x, y)] = tx >= 0.0 && ty >= 0.0 && tx < to.cols && ty < to.rows;
    }
  }
  return out;
}

}  // namespace

void ClassicalFlowOptions::check() const {
  if (preset < 0 || preset > 2) throw_input_error("classical flow", "preset", "expected 0, 1 or 2");
  if (finest_scale < -1 || finest_scale > 6)
    throw_input_error("classical flow", "finest_scale", "expected -1 (the preset's) or 0..6");
  if (!(fb_alpha >= 0.0)) throw_input_error("classical flow", "fb_alpha", "expected >= 0");
  if (!(fb_beta_px2 >= 0.0)) throw_input_error("classical flow", "fb_beta_px2", "expected >= 0");
}

std::vector<std::uint8_t> forward_backward_consistent(const bake::FlowField& forward, const bake::FlowField& backward,
                                                      double alpha, double beta_px2) {
  std::vector<std::uint8_t> ok(forward.num_pixels(), 0);
  const int wj = backward.width, hj = backward.height;
  parallel_for(0, forward.height, 8, [&](std::int64_t y) {
    for (int x = 0; x < forward.width; ++x) {
      const double u = forward.u(x, static_cast<int>(y)), v = forward.v(x, static_cast<int>(y));
      // The target in frame j, in index coordinates (pixel centres at integers).
      const double sx = x + u, sy = static_cast<double>(y) + v;
      if (!(sx >= -0.5 && sy >= -0.5 && sx < wj - 0.5 && sy < hj - 0.5)) continue;
      const double cx = std::clamp(sx, 0.0, wj - 1.0), cy = std::clamp(sy, 0.0, hj - 1.0);
      const int x0 = static_cast<int>(cx), y0 = static_cast<int>(cy);
      const int x1 = std::min(x0 + 1, wj - 1), y1 = std::min(y0 + 1, hj - 1);
      const double ax = cx - x0, ay = cy - y0;
      double b[2];
      for (int c = 0; c < 2; ++c) {
        const auto at = [&](int xx, int yy) { return static_cast<double>(backward.uv[backward.index(xx, yy) * 2 + c]); };
        b[c] = (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x1, y0)) + ay * ((1 - ax) * at(x0, y1) + ax * at(x1, y1));
      }
      const double du = u + b[0], dv = v + b[1];
      const double lhs = du * du + dv * dv;
      const double rhs = alpha * (u * u + v * v + b[0] * b[0] + b[1] * b[1]) + beta_px2;
      ok[forward.index(x, static_cast<int>(y))] = lhs <= rhs;
    }
  });
  return ok;
}

ClassicalFlow classical_flow(const ImageF& frame_i, const ImageF& frame_j, const ClassicalFlowOptions& options) {
  options.check();
  if (frame_i.width != frame_j.width || frame_i.height != frame_j.height || frame_i.channels != 3 ||
      frame_j.channels != 3)
    throw_input_error("classical flow", "frames", "expected two RGB images of one size");
  const cv::Mat gi = grey8(frame_i), gj = grey8(frame_j);
  ClassicalFlow out;
  out.forward = dis_flow(gi, gj, options);
  out.backward = dis_flow(gj, gi, options);
  out.consistent = forward_backward_consistent(out.forward, out.backward, options.fb_alpha, options.fb_beta_px2);
  return out;
}

}  // namespace adf::validate
