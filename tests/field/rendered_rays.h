#pragma once
// Comparing two renders of the same rays (field/field_renderer.h's RenderedRay), shared by the
// renderer tests of the field and bake stages.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "adf/field/field_renderer.h"

namespace adf::test {

// Bit-identical outputs: colour, opacity, the weight quantiles and the expected depth; with
// same_samples also the sample counts (a renderer whose rounds change may march a different
// number of samples past a ray's termination in its last round).
inline void expect_same_rays(const std::vector<field::RenderedRay>& a,
                             const std::vector<field::RenderedRay>& b, bool same_samples) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(std::memcmp(a[i].rgb.data(), b[i].rgb.data(), sizeof(float) * 3), 0) << "ray " << i;
    ASSERT_EQ(a[i].opacity, b[i].opacity) << "ray " << i;
    ASSERT_EQ(a[i].t_mid, b[i].t_mid) << "ray " << i;
    ASSERT_EQ(a[i].t_low, b[i].t_low) << "ray " << i;
    ASSERT_EQ(a[i].t_high, b[i].t_high) << "ray " << i;
    ASSERT_EQ(a[i].t_expected, b[i].t_expected) << "ray " << i;
    if (same_samples) {
      ASSERT_EQ(a[i].n_samples, b[i].n_samples) << "ray " << i;
    }
  }
}

}  // namespace adf::test
