#include "adf/field/holdout.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>

#include "adf/core/error.h"

namespace adf::field {
namespace {

bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      size_t ie = i, je = j;
      while (ie < a.size() && is_digit(a[ie])) ++ie;
      while (je < b.size() && is_digit(b[je])) ++je;
      size_t is = i, js = j;  // skip leading zeros
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      const int c = a.compare(is, ie - is, b, js, je - js);
      if (c != 0) return c < 0;
      i = ie, j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
  return a < b;  // equal by value ("01" vs "1"): the text decides
}

double estimated_motion_px(const HoldoutViews& views, int i, int j) {
  const auto vi = static_cast<size_t>(i), vj = static_cast<size_t>(j);
  const Rigid3d& cam_i = views.cam_from_world[vi];
  const Rigid3d& cam_j = views.cam_from_world[vj];
  const Eigen::Vector3d focus_cam_i = cam_i * views.focus_world;
  // A focus behind camera i (a capture looking away from the scene's centre): its distance.
  const double depth_z = focus_cam_i.z() > 1e-6 ? focus_cam_i.z() : std::max(focus_cam_i.norm(), 1e-6);
  const Rigid3d j_from_i = cam_j * cam_i.inverse();
  const Eigen::Vector2d centre_i = 0.5 * views.size_px[vi], centre_j = 0.5 * views.size_px[vj];
  constexpr int kGrid = 5;
  std::array<double, kGrid * kGrid> moved{};
  for (int gy = 0; gy < kGrid; ++gy)
    for (int gx = 0; gx < kGrid; ++gx) {
      const Eigen::Vector2d frac(0.1 + 0.8 * gx / (kGrid - 1), 0.1 + 0.8 * gy / (kGrid - 1));
      const Eigen::Vector2d pixel_i = frac.cwiseProduct(views.size_px[vi]);
      const Eigen::Vector3d point_cam_i((pixel_i - centre_i).x() / views.focal_px[vi] * depth_z,
                                        (pixel_i - centre_i).y() / views.focal_px[vi] * depth_z, depth_z);
      const Eigen::Vector3d point_cam_j = j_from_i * point_cam_i;
      double& m = moved[static_cast<size_t>(gy * kGrid + gx)];
      if (point_cam_j.z() <= 1e-9) {
        m = std::numeric_limits<double>::infinity();
        continue;
      }
      const Eigen::Vector2d pixel_j = centre_j + views.focal_px[vj] * point_cam_j.head<2>() / point_cam_j.z();
      m = (pixel_j - pixel_i).norm();
    }
  std::nth_element(moved.begin(), moved.begin() + moved.size() / 2, moved.end());
  return moved[moved.size() / 2];
}

HoldoutSelection select_holdout(const HoldoutViews& views, int holdout, int holdout_pairs) {
  const int n = static_cast<int>(views.names.size());
  ADF_CHECK(views.cam_from_world.size() == views.names.size() && views.focal_px.size() == views.names.size() &&
                views.size_px.size() == views.names.size(),
            "one pose, focal length and image size per view name");
  if (holdout < 0 || holdout == 1) throw_input_error("train options", "--holdout", "expected 0 (none) or K >= 2");
  if (holdout_pairs < 0 || (holdout_pairs > 0 && holdout_pairs < 4))
    throw_input_error("train options", "--holdout-pairs",
                      "expected 0 (none) or K >= 4 (two neighbouring photos out of every K)");
  HoldoutSelection s;
  s.held_out.assign(static_cast<size_t>(n), false);
  if (holdout > 0)
    for (int v = 0; v < n; v += holdout) s.held_out[static_cast<size_t>(v)] = true;
  if (holdout_pairs == 0) return s;

  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return natural_less(views.names[static_cast<size_t>(a)], views.names[static_cast<size_t>(b)]);
  });
  std::vector<int> position(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) position[static_cast<size_t>(order[static_cast<size_t>(k)])] = k;
  std::vector<bool> in_pair(static_cast<size_t>(n), false);
  const int k = holdout_pairs;
  for (int start = 0; start + k / 2 < n; start += k) {
    HoldoutPair p;
    p.i = order[static_cast<size_t>(start + k / 2 - 1)];
    if (in_pair[static_cast<size_t>(p.i)]) continue;
    // The free views by estimated motion; the first that moves at least kMinPairMotionPx, else
    // the one that moves most.
    // Listed in capture order from i's successor on, so that of equal motions the successor
    // (then the nearest in capture order after it) wins.
    std::vector<std::pair<double, int>> candidates;
    for (int step = 1; step < n; ++step) {
      const int v = order[static_cast<size_t>((position[static_cast<size_t>(p.i)] + step) % n)];
      if (!in_pair[static_cast<size_t>(v)]) candidates.emplace_back(estimated_motion_px(views, p.i, v), v);
    }
    if (candidates.empty()) continue;
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    auto pick = std::find_if(candidates.begin(), candidates.end(),
                             [](const auto& c) { return c.first >= kMinPairMotionPx; });
    if (pick == candidates.end()) pick = candidates.end() - 1;
    p.j = pick->second;
    p.motion_px = pick->first;
    p.consecutive = position[static_cast<size_t>(p.j)] == position[static_cast<size_t>(p.i)] + 1;
    in_pair[static_cast<size_t>(p.i)] = in_pair[static_cast<size_t>(p.j)] = true;
    s.held_out[static_cast<size_t>(p.i)] = s.held_out[static_cast<size_t>(p.j)] = true;
    s.pairs.push_back(p);
  }
  return s;
}

}  // namespace adf::field
