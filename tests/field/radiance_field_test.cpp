#include "adf/field/radiance_field.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "adf/core/parallel.h"
#include "adf/field/gradient_buffer.h"
#include "adf/field/reference_field.h"
#include "adf/field/workspace.h"
#include "field_test_samples.h"
#include "test_fields.h"

namespace adf::field {
namespace {


// Grid values of order one (instead of the 1e-4 initialisation) so the MLP sees varied
// inputs and its ReLUs take both branches.
void randomize_grid(RadianceField& field, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (float& v : field.grid_params()) v = u(rng);
}

struct LossWeights {
  std::vector<float> dL_dsigma;
  std::vector<Eigen::Vector3f> dL_drgb;
};

LossWeights loss_weights(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  LossWeights w;
  for (std::size_t i = 0; i < n; ++i) {
    w.dL_dsigma.push_back(u(rng));
    w.dL_drgb.emplace_back(u(rng), u(rng), u(rng));
  }
  return w;
}

struct FastResult {
  std::vector<float> sigma;
  std::vector<Eigen::Vector3f> rgb;
  Gradients grads;
};

// The trainer's deterministic protocol: n_chunks fixed contiguous chunks, chunk i -> buffer i,
// then the fixed-order reduction.
FastResult fast_forward_backward(const RadianceField& field, const test::SampleSet& set, const LossWeights& w,
                                 int n_chunks) {
  const std::size_t n = set.positions.size();
  FastResult out;
  out.sigma.assign(n, 0.0f);
  out.rgb.assign(n, Eigen::Vector3f::Zero());
  std::vector<GradientBuffer> buffers;
  std::vector<Workspace> workspaces;
  for (int i = 0; i < n_chunks; ++i) {
    buffers.emplace_back(field.layout());
    workspaces.emplace_back();
  }
  adf::parallel_for(0, n_chunks, 1, [&](std::int64_t i) {
    const std::size_t b = n * static_cast<std::size_t>(i) / static_cast<std::size_t>(n_chunks);
    const std::size_t e = n * static_cast<std::size_t>(i + 1) / static_cast<std::size_t>(n_chunks);
    const std::size_t len = e - b;
    Workspace& ws = workspaces[static_cast<std::size_t>(i)];
    field.forward(std::span(set.positions).subspan(b, len), std::span(set.dirs).subspan(b, len),
                  std::span(out.sigma).subspan(b, len), std::span(out.rgb).subspan(b, len), ws);
    field.backward(ws, std::span(w.dL_dsigma).subspan(b, len), std::span(w.dL_drgb).subspan(b, len),
                   buffers[static_cast<std::size_t>(i)]);
  });
  out.grads.allocate(field.layout());
  reduce_gradients(buffers, out.grads);
  return out;
}

template <typename Real>
std::vector<Real> reference_gradients(const ReferenceField<Real>& ref, const test::SampleSet& set,
                                      const LossWeights& w) {
  std::vector<Real> grad(static_cast<std::size_t>(ref.layout().n_params()), Real(0));
  for (std::size_t s = 0; s < set.positions.size(); ++s) {
    const Real drgb[3] = {Real(w.dL_drgb[s].x()), Real(w.dL_drgb[s].y()), Real(w.dL_drgb[s].z())};
    ref.backward(set.positions[s], set.dirs[s], Real(w.dL_dsigma[s]), drgb, grad);
  }
  return grad;
}

// Parameter groups whose gradients share a scale: the grid levels and each matrix.
std::vector<std::pair<std::int64_t, std::int64_t>> param_groups(const ParamLayout& layout) {
  std::vector<std::pair<std::int64_t, std::int64_t>> groups;
  for (const GridLevel& l : layout.levels) groups.emplace_back(l.offset, l.offset + std::int64_t{l.n_entries} * 2);
  for (const auto* layers : {&layout.density_layers, &layout.color_layers})
    for (const MatrixLayout& m : *layers) groups.emplace_back(m.offset, m.offset + m.size());
  return groups;
}

void expect_matches_reference(const FieldConfig& config, int n, int n_chunks) {
  RadianceField field(config);
  randomize_grid(field, 17);
  const test::SampleSet set = test::ray_samples(n, 23);
  const LossWeights w = loss_weights(static_cast<std::size_t>(n), 29);
  const FastResult fast = fast_forward_backward(field, set, w, n_chunks);
  const ReferenceField<double> ref(config, field.params());
  for (int s = 0; s < n; ++s) {
    const auto o = ref.forward(set.positions[static_cast<std::size_t>(s)], set.dirs[static_cast<std::size_t>(s)]);
    // 1e-5 relative: float32 kernels against double, through 4 matrix products of <= 64 terms.
    EXPECT_NEAR(fast.sigma[static_cast<std::size_t>(s)], o.sigma, 1e-5 * o.sigma) << "sample " << s;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(fast.rgb[static_cast<std::size_t>(s)][c], o.rgb[c], 1e-5) << "sample " << s;  // rgb in (0,1)
  }
  const std::vector<double> g_ref = reference_gradients(ref, set, w);
  for (const auto& [b, e] : param_groups(field.layout())) {
    double scale = 0.0;
    for (std::int64_t i = b; i < e; ++i) scale = std::max(scale, std::abs(g_ref[static_cast<std::size_t>(i)]));
    int bad = 0;
    for (std::int64_t i = b; i < e; ++i) {
      const double r = g_ref[static_cast<std::size_t>(i)];
      const double f = static_cast<double>(fast.grads.values[static_cast<std::size_t>(i)]);
      // 1e-4 of the group's largest gradient: float32 sums over up to 300 samples of products
      // that cancel; exact zeros (untouched grid entries) must stay exactly zero.
      if (std::abs(f - r) > 1e-4 * scale || ((r == 0.0) != (f == 0.0))) {
        if (++bad <= 5) ADD_FAILURE() << "param " << i << " fast " << f << " reference " << r << " scale " << scale;
      }
    }
    EXPECT_EQ(bad, 0) << "group [" << b << ", " << e << ")";
  }
}

TEST(RadianceField, FastKernelsMatchReferenceSmallConfig) {
  for (const int n : {1, 37, 128, 300}) {  // single sample, tails, exact block, several blocks
    SCOPED_TRACE(n);
    expect_matches_reference(adf::test::kernel_test_config(), n, 2);
  }
}

TEST(RadianceField, FastKernelsMatchReferenceDefaultConfig) {
  expect_matches_reference(FieldConfig{}, 77, 3);
}

TEST(RadianceField, InferencePathsEqualTrainingForward) {
  RadianceField field(adf::test::kernel_test_config());
  randomize_grid(field, 3);
  const test::SampleSet set = test::ray_samples(201, 5);
  const std::size_t n = set.positions.size();
  std::vector<float> sigma(n), sigma_inf(n), sigma_density(n);
  std::vector<Eigen::Vector3f> rgb(n), rgb_inf(n);
  Workspace ws;
  field.forward(set.positions, set.dirs, sigma, rgb, ws);
  field.forward_inference(set.positions, set.dirs, sigma_inf, rgb_inf);
  field.forward_density(set.positions, sigma_density);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(sigma[i], sigma_inf[i]);  // same kernels, same order: bit-identical
    EXPECT_EQ(sigma[i], sigma_density[i]);
    EXPECT_EQ(rgb[i], rgb_inf[i]);
  }
}

TEST(RadianceField, DeferredColourEqualsInferenceOnAnySubset) {
  RadianceField field(adf::test::kernel_test_config());
  randomize_grid(field, 4);
  const test::SampleSet set = test::ray_samples(201, 6);
  const std::size_t n = set.positions.size();
  const auto geo = static_cast<std::size_t>(field.config().geo_feature_dims);
  std::vector<float> sigma_inf(n), sigma(n), features(n * geo);
  std::vector<Eigen::Vector3f> rgb_inf(n);
  field.forward_inference(set.positions, set.dirs, sigma_inf, rgb_inf);
  field.forward_density_features(set.positions, sigma, features);
  // Every third sample, so the subset's blocks hold other samples than the full batch's did.
  std::vector<float> sub_features;
  std::vector<Eigen::Vector3f> sub_dirs;
  std::vector<std::size_t> picked;
  for (std::size_t i = 0; i < n; i += 3) {
    picked.push_back(i);
    sub_dirs.push_back(set.dirs[i]);
    sub_features.insert(sub_features.end(), features.begin() + static_cast<std::ptrdiff_t>(i * geo),
                        features.begin() + static_cast<std::ptrdiff_t>((i + 1) * geo));
  }
  std::vector<Eigen::Vector3f> sub_rgb(picked.size());
  field.forward_color(sub_features, sub_dirs, sub_rgb);
  // The MLP kernels compute each sample's column on its own: bit-identical whatever the batch.
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(sigma[i], sigma_inf[i]);
  for (std::size_t j = 0; j < picked.size(); ++j) EXPECT_EQ(sub_rgb[j], rgb_inf[picked[j]]);
  // The same subset read in place by row index, in another order (the renderers' call).
  std::vector<int> rows;
  for (auto it = picked.rbegin(); it != picked.rend(); ++it) rows.push_back(static_cast<int>(*it));
  std::vector<Eigen::Vector3f> row_rgb(rows.size());
  field.forward_color(features, set.dirs, rows, row_rgb);
  for (std::size_t j = 0; j < rows.size(); ++j) EXPECT_EQ(row_rgb[j], rgb_inf[static_cast<std::size_t>(rows[j])]);
}

// Central differences of L = sum_s dL_dsigma_s sigma_s + dL_drgb_s . rgb_s through the double
// reference, on grid entries (touched and untouched) and on samples of every matrix.
TEST(RadianceField, ReferenceGradientsMatchFiniteDifferences) {
  const FieldConfig config = adf::test::kernel_test_config();
  RadianceField field(config);
  randomize_grid(field, 31);
  const test::SampleSet set = test::ray_samples(12, 37);
  const LossWeights w = loss_weights(set.positions.size(), 41);
  ReferenceField<double> ref(config, field.params());
  const std::vector<double> grad = reference_gradients(ref, set, w);
  auto loss = [&]() {
    double l = 0.0;
    for (std::size_t s = 0; s < set.positions.size(); ++s) {
      const auto o = ref.forward(set.positions[s], set.dirs[s]);
      l += static_cast<double>(w.dL_dsigma[s]) * o.sigma;
      for (int c = 0; c < 3; ++c) l += double{w.dL_drgb[s][c]} * o.rgb[c];
    }
    return l;
  };
  std::vector<std::int64_t> picks;
  std::mt19937 rng(43);
  std::vector<std::int64_t> touched, untouched;
  for (std::int64_t i = 0; i < field.layout().n_grid_params; ++i)
    (grad[static_cast<std::size_t>(i)] != 0.0 ? touched : untouched).push_back(i);
  ASSERT_GE(touched.size(), 60u);
  for (std::size_t k = 0; k < 60; ++k) picks.push_back(touched[k * touched.size() / 60]);  // spread over levels
  for (std::size_t k = 0; k < 10; ++k) picks.push_back(untouched[k * untouched.size() / 10]);
  for (const auto* layers : {&field.layout().density_layers, &field.layout().color_layers})
    for (const MatrixLayout& m : *layers) {
      std::uniform_int_distribution<std::int64_t> pick(m.offset, m.offset + m.size() - 1);
      for (int k = 0; k < 30; ++k) picks.push_back(pick(rng));
    }
  const double h = 1e-6;
  for (const std::int64_t i : picks) {
    double& p = ref.params()[static_cast<std::size_t>(i)];
    const double saved = p;
    p = saved + h;
    const double up = loss();
    p = saved - h;
    const double down = loss();
    p = saved;
    const double fd = (up - down) / (2 * h);
    // 1e-6 absolute + 1e-5 relative: central-difference truncation O(h^2) and double rounding
    // of ~1e-16 / h on a loss of order ten.
    EXPECT_NEAR(grad[static_cast<std::size_t>(i)], fd, 1e-6 + 1e-5 * std::abs(fd)) << "param " << i;
  }
}

TEST(RadianceField, SameSeedSameParameters) {
  FieldConfig c = adf::test::kernel_test_config();
  const RadianceField a(c), b(c);
  EXPECT_TRUE(std::equal(a.params().begin(), a.params().end(), b.params().begin()));
  c.seed += 1;
  const RadianceField other(c);
  EXPECT_FALSE(std::equal(a.params().begin(), a.params().end(), other.params().begin()));
  const auto grid = a.params().first(static_cast<std::size_t>(a.layout().n_grid_params));
  EXPECT_LE(*std::max_element(grid.begin(), grid.end()), 1e-4f);
  EXPECT_GE(*std::min_element(grid.begin(), grid.end()), -1e-4f);
  const MatrixLayout& m = a.layout().color_layers[1];  // 64 x 64: bound sqrt(6 / 128)
  const auto wts = a.params().subspan(static_cast<std::size_t>(m.offset), static_cast<std::size_t>(m.size()));
  const float bound = std::sqrt(6.0f / 128.0f);
  EXPECT_LE(*std::max_element(wts.begin(), wts.end()), bound);
  EXPECT_GE(*std::min_element(wts.begin(), wts.end()), -bound);
  EXPECT_GT(*std::max_element(wts.begin(), wts.end()), 0.9f * bound);  // actually spans the range
}

TEST(RadianceField, GradientsIndependentOfThreadCount) {
  RadianceField field(adf::test::kernel_test_config());
  randomize_grid(field, 53);
  const test::SampleSet set = test::ray_samples(777, 59);
  const LossWeights w = loss_weights(set.positions.size(), 61);
  FastResult one, two;
  tbb::task_arena(1).execute([&] { one = fast_forward_backward(field, set, w, 4); });
  tbb::task_arena(2).execute([&] { two = fast_forward_backward(field, set, w, 4); });
  EXPECT_TRUE(one.grads.values == two.grads.values);  // bit-identical
  EXPECT_TRUE(one.grads.chunk_touched == two.grads.chunk_touched);
}

TEST(RadianceField, ReductionClearsBuffersForTheNextStep) {
  RadianceField field(adf::test::kernel_test_config());
  randomize_grid(field, 67);
  const test::SampleSet set = test::ray_samples(150, 71);
  const LossWeights w = loss_weights(set.positions.size(), 73);
  GradientBuffer buffer(field.layout());
  Workspace ws;
  Gradients first, second;
  first.allocate(field.layout());
  second.allocate(field.layout());
  std::vector<float> sigma(set.positions.size());
  std::vector<Eigen::Vector3f> rgb(set.positions.size());
  std::span<GradientBuffer> one_buffer(&buffer, 1);
  for (Gradients* g : {&first, &second}) {
    field.forward(set.positions, set.dirs, sigma, rgb, ws);
    field.backward(ws, w.dL_dsigma, w.dL_drgb, buffer);
    reduce_gradients(one_buffer, *g);
  }
  EXPECT_TRUE(first.values == second.values);  // the second step did not see the first's sums
  const float* grid = buffer.grid();
  for (std::int64_t i = 0; i < buffer.n_grid(); ++i) ASSERT_EQ(grid[i], 0.0f);
}

// ---- fp16 inference snapshot ---------------------------------------------------------------

struct InferenceOut {
  std::vector<float> sigma;
  std::vector<Eigen::Vector3f> rgb;
};

InferenceOut infer(const RadianceField& field, const test::SampleSet& set) {
  InferenceOut o{std::vector<float>(set.positions.size()), std::vector<Eigen::Vector3f>(set.positions.size())};
  field.forward_inference(set.positions, set.dirs, o.sigma, o.rgb);
  return o;
}

// Deferred colour (forward_density_features then forward_color) and density-only inference
// give forward_inference's outputs `expected` bit for bit.
void expect_split_inference_equals(const RadianceField& field, const test::SampleSet& set, const InferenceOut& expected) {
  const auto geo = static_cast<std::size_t>(field.config().geo_feature_dims);
  std::vector<float> sigma(set.positions.size()), features(set.positions.size() * geo), sigma_only(set.positions.size());
  std::vector<Eigen::Vector3f> rgb(set.positions.size());
  field.forward_density_features(set.positions, sigma, features);
  field.forward_density(set.positions, sigma_only);
  field.forward_color(features, set.dirs, rgb);
  EXPECT_TRUE(sigma == expected.sigma);
  EXPECT_TRUE(sigma_only == expected.sigma);
  EXPECT_TRUE(rgb == expected.rgb);
}

InferenceOut train_forward(const RadianceField& field, const test::SampleSet& set) {
  InferenceOut o{std::vector<float>(set.positions.size()), std::vector<Eigen::Vector3f>(set.positions.size())};
  Workspace ws;
  field.forward(set.positions, set.dirs, o.sigma, o.rgb, ws);
  return o;
}

// |W| x: how far a perturbation bounded by `in` (per input) can move each output of a linear
// layer; ReLU is 1-Lipschitz per element, so chaining this through the layers bounds the MLP.
std::vector<double> abs_propagate(const RadianceField& field, const MatrixLayout& m, const std::vector<double>& in) {
  std::vector<double> out(static_cast<std::size_t>(m.rows), 0.0);
  const auto p = field.params();
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      out[static_cast<std::size_t>(r)] +=
          std::abs(double{p[static_cast<std::size_t>(m.offset + std::int64_t{r} * m.cols + c)]}) * in[static_cast<std::size_t>(c)];
  return out;
}

// Bounds, from the field's own weights, of |log sigma_half - log sigma| and |rgb_half - rgb|:
// every encoding input moves by <= 2^-11 * max |grid entry| (hash_grid_test derives it); the
// density MLP then moves its outputs by <= |W1| |W0| that, the colour MLP (SH inputs unchanged)
// its pre-sigmoid outputs by <= |W2| |W1| |W0| those, and the sigmoid is 1/4-Lipschitz.
struct HalfBounds {
  double log_sigma = 0.0;
  double rgb = 0.0;
};

HalfBounds half_bounds(const RadianceField& field) {
  const auto grid = field.params().first(static_cast<std::size_t>(field.layout().n_grid_params));
  double max_entry = 0.0;
  for (const float v : grid) max_entry = std::max(max_entry, std::abs(double{v}));
  std::vector<double> d(static_cast<std::size_t>(field.config().encoding_dims()), 0x1p-11 * std::max(max_entry, 0x1p-14));
  for (const MatrixLayout& m : field.layout().density_layers) d = abs_propagate(field, m, d);
  HalfBounds b;
  b.log_sigma = d[0];
  d.resize(static_cast<std::size_t>(field.config().color_input_dims()), 0.0);  // SH rows: no change
  for (const MatrixLayout& m : field.layout().color_layers) d = abs_propagate(field, m, d);
  for (const double v : d) b.rgb = std::max(b.rgb, 0.25 * v);
  return b;
}

std::string print_g(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

void expect_frozen_within_bounds(RadianceField& field, const test::SampleSet& set) {
  const InferenceOut fp32 = infer(field, set);
  field.freeze_inference_grid();
  ASSERT_TRUE(field.has_inference_grid());
  const InferenceOut half = infer(field, set);
  const HalfBounds b = half_bounds(field);
  double max_log_sigma = 0.0, max_rgb = 0.0;
  for (std::size_t i = 0; i < set.positions.size(); ++i) {
    const double dl = std::abs(std::log(double{half.sigma[i]}) - std::log(double{fp32.sigma[i]}));
    max_log_sigma = std::max(max_log_sigma, dl);
    // + 1e-5: float32 rounding of both evaluations (MLP sums of <= 64 terms, then exp).
    EXPECT_LE(dl, b.log_sigma + 1e-5) << "sample " << i;
    for (int c = 0; c < 3; ++c) {
      const double dc = std::abs(double{half.rgb[i][c]} - double{fp32.rgb[i][c]});
      max_rgb = std::max(max_rgb, dc);
      EXPECT_LE(dc, b.rgb + 1e-6) << "sample " << i;  // + 1e-6: float32 rounding, rgb in (0, 1)
    }
  }
  EXPECT_GT(max_log_sigma + max_rgb, 0.0);  // the fp16 grid was really used
  // The bounds above are worst cases over all sign patterns (0.016 and 0.62 on the perturbed
  // default field); the measured differences are 100x smaller (1.5e-4 and 1.5e-5 there). What
  // a render can show: 1e-3 in rgb is a quarter of an 8-bit level, 2e-3 in log sigma moves
  // every alpha = 1 - exp(-sigma dt) by < 0.2% of itself.
  EXPECT_LE(max_log_sigma, 2e-3);
  EXPECT_LE(max_rgb, 1e-3);
  ::testing::Test::RecordProperty("max_log_sigma_diff", print_g(max_log_sigma) + " bound " + print_g(b.log_sigma));
  ::testing::Test::RecordProperty("max_rgb_diff", print_g(max_rgb) + " bound " + print_g(b.rgb));

  // Deferred colour still matches forward_inference bit for bit on the frozen grid.
  expect_split_inference_equals(field, set, half);
  // Training never uses the snapshot.
  const InferenceOut train = train_forward(field, set);
  EXPECT_TRUE(train.sigma == fp32.sigma);
  EXPECT_TRUE(train.rgb == fp32.rgb);
}

TEST(RadianceField, FrozenInferenceIsWithinTheFp16BoundOnAFreshField) {
  RadianceField field(FieldConfig{});  // grid in [-1e-4, 1e-4], some entries binary16-subnormal
  expect_frozen_within_bounds(field, test::ray_samples(300, 81));
}

TEST(RadianceField, FrozenInferenceIsWithinTheFp16BoundOnAPerturbedField) {
  for (const FieldConfig& config : {adf::test::kernel_test_config(), FieldConfig{}}) {
    RadianceField field(config);
    randomize_grid(field, 83);  // entries in [-1, 1]: every MLP input of order one
    expect_frozen_within_bounds(field, test::ray_samples(300, 85));
  }
}

using Mutation = void (*)(RadianceField&);

// For each mutation: a fresh field (grid from grid_seed) with a snapshot frozen by `freeze`; the
// mutation must drop it (`has` false), and inference is then the fp32 path on the new
// parameters, bit for bit.
void expect_each_mutation_drops(std::initializer_list<Mutation> mutations, std::uint32_t grid_seed,
                                void (RadianceField::*freeze)(), bool (RadianceField::*has)() const,
                                const test::SampleSet& set) {
  int which = 0;
  for (const Mutation mutate : mutations) {
    SCOPED_TRACE(which++);
    RadianceField field(adf::test::kernel_test_config());
    randomize_grid(field, grid_seed);
    (field.*freeze)();
    ASSERT_TRUE((field.*has)());
    mutate(field);
    EXPECT_FALSE((field.*has)());
    const InferenceOut inf = infer(field, set), train = train_forward(field, set);
    EXPECT_TRUE(inf.sigma == train.sigma);
    EXPECT_TRUE(inf.rgb == train.rgb);
  }
}

// Each way of changing the parameters drops the snapshot; a stale fp16 table would give the old
// grid's values (far from the new fp32 ones), or at least not the fp32 path's bits.
TEST(RadianceField, MutatingTheParametersDropsTheInferenceGrid) {
  const test::SampleSet set = test::ray_samples(200, 87);
  const std::initializer_list<Mutation> mutations = {
      +[](RadianceField& f) { randomize_grid(f, 91); },  // through grid_params()
      +[](RadianceField& f) { f.params()[7] += 0.5f; },
      +[](RadianceField& f) { f.mlp_params()[3] *= -1.0f; },
      +[](RadianceField& f) { f.weights(f.layout().density_layers[0])[1] += 0.25f; },
      +[](RadianceField& f) { f.initialize(5); },
  };
  expect_each_mutation_drops(mutations, 89, &RadianceField::freeze_inference_grid, &RadianceField::has_inference_grid,
                             set);
  // Re-freezing after a change picks the change up: a new grid gives new fp16 results.
  RadianceField field(adf::test::kernel_test_config());
  randomize_grid(field, 93);
  field.freeze_inference_grid();
  const InferenceOut before = infer(field, set);
  randomize_grid(field, 95);
  field.freeze_inference_grid();
  const InferenceOut after = infer(field, set);
  EXPECT_FALSE(before.sigma == after.sigma);
}

TEST(RadianceField, CopiesCarryTheSnapshotOfTheirOwnParameters) {
  const test::SampleSet set = test::ray_samples(150, 97);
  RadianceField a(adf::test::kernel_test_config());
  randomize_grid(a, 99);
  a.freeze_inference_grid();
  const InferenceOut frozen = infer(a, set);
  RadianceField b = a;  // copy: same parameters, same snapshot
  EXPECT_TRUE(b.has_inference_grid());
  EXPECT_TRUE(infer(b, set).sigma == frozen.sigma);
  randomize_grid(b, 101);  // the copy's change leaves the original's snapshot alone
  EXPECT_FALSE(b.has_inference_grid());
  EXPECT_TRUE(a.has_inference_grid());
  EXPECT_TRUE(infer(a, set).sigma == frozen.sigma);
  const RadianceField c = std::move(a);
  EXPECT_TRUE(c.has_inference_grid());
  EXPECT_TRUE(infer(c, set).rgb == frozen.rgb);
}

TEST(RadianceField, FreezeIsANoOpWithoutTwoFeaturesPerLevel) {
  FieldConfig config = adf::test::kernel_test_config();
  config.n_features_per_level = 4;
  RadianceField field(config);
  randomize_grid(field, 103);
  const test::SampleSet set = test::ray_samples(100, 105);
  const InferenceOut before = infer(field, set);
  field.freeze_inference_grid();
  EXPECT_FALSE(field.has_inference_grid());
  EXPECT_TRUE(infer(field, set).sigma == before.sigma);
}

// ---- bf16 inference network ------------------------------------------------------------------

// The bf16 layers against the fp32 ones on a trained-like field (grid entries of order one, so
// every MLP input matters). Tolerances: a bf16 layer is within 2^-7 of sum |w x| (mlp_bf16_test);
// over the 2 density and 3 colour layers the measured differences on these fields are ~2e-3 in
// log sigma and ~1e-3 in rgb (recorded below). The limits are what a render could show: 0.02 in
// log sigma moves each alpha = 1 - exp(-sigma dt) by < 2% of itself, which moves a midpoint depth
// by a small fraction of a sample step; 4e-3 in rgb is one 8-bit level.
TEST(RadianceField, FrozenNetworkIsWithinBf16RoundingOfTheFp32Layers) {
  if (!bf16_layers_supported()) GTEST_SKIP() << "this build has no AVX512-BF16 kernel";
  for (const FieldConfig& config : {adf::test::kernel_test_config(), FieldConfig{}}) {
    RadianceField field(config);
    randomize_grid(field, 107);
    const test::SampleSet set = test::ray_samples(400, 109);
    field.freeze_inference_grid();
    const InferenceOut fp32 = infer(field, set);
    field.freeze_inference_network();
    ASSERT_TRUE(field.has_inference_network());
    const InferenceOut bf16 = infer(field, set);
    double max_log_sigma = 0.0, max_rgb = 0.0;
    for (std::size_t i = 0; i < set.positions.size(); ++i) {
      max_log_sigma = std::max(max_log_sigma, std::abs(std::log(double{bf16.sigma[i]}) - std::log(double{fp32.sigma[i]})));
      for (int c = 0; c < 3; ++c) max_rgb = std::max(max_rgb, std::abs(double{bf16.rgb[i][c]} - double{fp32.rgb[i][c]}));
    }
    EXPECT_GT(max_log_sigma, 0.0);  // the bf16 layers were really used
    EXPECT_LE(max_log_sigma, 0.02);
    EXPECT_LE(max_rgb, 4e-3);
    ::testing::Test::RecordProperty("max_log_sigma_diff", print_g(max_log_sigma));
    ::testing::Test::RecordProperty("max_rgb_diff", print_g(max_rgb));

    // Deferred colour and density-only inference still match forward_inference bit for bit.
    expect_split_inference_equals(field, set, bf16);
    // Training never uses it: the fp32 forward of the unfrozen copy.
    RadianceField unfrozen(config);
    randomize_grid(unfrozen, 107);
    const InferenceOut train = train_forward(field, set), ref = train_forward(unfrozen, set);
    EXPECT_TRUE(train.sigma == ref.sigma);
    EXPECT_TRUE(train.rgb == ref.rgb);
  }
}

// A stale bf16 snapshot would keep the old weights: every parameter accessor drops it.
TEST(RadianceField, MutatingTheParametersDropsTheInferenceNetwork) {
  if (!bf16_layers_supported()) GTEST_SKIP() << "this build has no AVX512-BF16 kernel";
  const test::SampleSet set = test::ray_samples(200, 111);
  const std::initializer_list<Mutation> mutations = {
      +[](RadianceField& f) { f.mlp_params()[3] *= -1.0f; },
      +[](RadianceField& f) { f.weights(f.layout().color_layers[1])[2] += 0.25f; },
      +[](RadianceField& f) { f.params()[f.layout().n_grid_params] += 0.5f; },
      +[](RadianceField& f) { f.initialize(7); },
  };
  expect_each_mutation_drops(mutations, 113, &RadianceField::freeze_inference_network,
                             &RadianceField::has_inference_network, set);
  // Copies carry the snapshot of their own weights.
  RadianceField a(adf::test::kernel_test_config());
  randomize_grid(a, 115);
  a.freeze_inference_network();
  const InferenceOut frozen = infer(a, set);
  RadianceField b = a;
  EXPECT_TRUE(b.has_inference_network());
  EXPECT_TRUE(infer(b, set).rgb == frozen.rgb);
  b.mlp_params()[0] += 1.0f;
  EXPECT_TRUE(a.has_inference_network());
  EXPECT_TRUE(infer(a, set).rgb == frozen.rgb);
}

// Training in bf16 (freeze_training_network): the forward is the bf16 inference's (the same
// kernels), and the gradients are the fp32 ones within what bf16 rounding does to them. Each
// factor of every MLP product is rounded by <= 2^-8 of itself, in the forward too, so the
// activations a gradient multiplies move as well, and the differences compound layer by layer:
// on these fields the relative L2 difference per matrix and per grid level is 0.03-0.09 (the
// output layer's weight gradient, one rounding away, < 0.02; the largest is recorded below).
// The limit 0.15 catches a wrong layer, transpose or lane (an O(1) difference); whether bf16
// gradients train as well is measured on the labels (docs/benchmarks.md).
TEST(RadianceField, TrainingNetworkGradientsAreWithinBf16RoundingOfFp32) {
  if (!RadianceField::training_network_supported()) GTEST_SKIP() << "this build has no AVX512-BF16 kernel";
  for (const FieldConfig& config : {adf::test::kernel_test_config(), FieldConfig{}}) {
    RadianceField field(config);
    randomize_grid(field, 121);
    const test::SampleSet set = test::ray_samples(600, 123);
    const LossWeights w = loss_weights(set.positions.size(), 125);
    const FastResult fp32 = fast_forward_backward(field, set, w, 2);
    field.freeze_training_network();
    ASSERT_TRUE(field.has_training_network());
    const FastResult bf16 = fast_forward_backward(field, set, w, 2);
    // The forward is the inference network's: the same layers, bit for bit.
    RadianceField inference = field;
    inference.freeze_inference_network();
    const InferenceOut inf = infer(inference, set);
    EXPECT_TRUE(inf.sigma == bf16.sigma);
    EXPECT_TRUE(inf.rgb == bf16.rgb);
    double worst = 0.0;
    for (const auto& [b, e] : param_groups(field.layout())) {
      double diff = 0.0, norm = 0.0;
      for (std::int64_t i = b; i < e; ++i) {
        const double r = fp32.grads.values[static_cast<std::size_t>(i)], f = bf16.grads.values[static_cast<std::size_t>(i)];
        diff += (f - r) * (f - r), norm += r * r;
      }
      if (norm == 0.0) continue;  // a level no sample touched
      const double rel = std::sqrt(diff / norm);
      EXPECT_LE(rel, 0.15) << "group [" << b << ", " << e << ")";
      worst = std::max(worst, rel);
    }
    EXPECT_GT(worst, 0.0);  // the bf16 layers were really used
    ::testing::Test::RecordProperty("worst_relative_gradient_diff", print_g(worst));
  }
}

TEST(RadianceField, MutatingTheParametersDropsTheTrainingNetwork) {
  if (!RadianceField::training_network_supported()) GTEST_SKIP() << "this build has no AVX512-BF16 kernel";
  const test::SampleSet set = test::ray_samples(200, 127);
  const std::initializer_list<Mutation> mutations = {
      +[](RadianceField& f) { f.mlp_params()[3] *= -1.0f; },
      +[](RadianceField& f) { f.params()[f.layout().n_grid_params] += 0.5f; },
      +[](RadianceField& f) { f.initialize(9); },
  };
  int which = 0;
  for (const Mutation mutate : mutations) {
    SCOPED_TRACE(which++);
    RadianceField field(adf::test::kernel_test_config());
    randomize_grid(field, 129);
    field.freeze_training_network();
    ASSERT_TRUE(field.has_training_network());
    mutate(field);
    EXPECT_FALSE(field.has_training_network());
    // The training forward is then the fp32 path on the new parameters (as the unfrozen
    // inference), bit for bit.
    const InferenceOut train = train_forward(field, set), inf = infer(field, set);
    EXPECT_TRUE(train.sigma == inf.sigma);
    EXPECT_TRUE(train.rgb == inf.rgb);
  }
}

}  // namespace
}  // namespace adf::field
