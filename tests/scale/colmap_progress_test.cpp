// Progress of a running COLMAP step from the lines it logs (adf/app/colmap_progress.h); the
// lines are COLMAP 3.8's, as in a real `adf pose` log.
#include "adf/app/colmap_progress.h"

#include <gtest/gtest.h>

namespace adf::app {
namespace {

TEST(ColmapProgress, ReadsTheLastProgressLineOfEachStep) {
  EXPECT_FALSE(parse_colmap_progress("", 24));
  EXPECT_FALSE(parse_colmap_progress("Feature extraction\n=====\n", 24));
  const auto fe = parse_colmap_progress(
      "Processed file [1/24]\n  Name: 0001.png\n  Features: 69\nProcessed file [2/24]\n  Name: 0002.png\n", 24);
  ASSERT_TRUE(fe);
  EXPECT_EQ(fe->done, 2);
  EXPECT_EQ(fe->total, 24);
  const auto seq = parse_colmap_progress("Matching image [9/250] in 0.366s\nMatching image [10/250] in 0.3", 250);
  ASSERT_TRUE(seq);
  EXPECT_EQ(seq->done, 10);
  EXPECT_EQ(seq->total, 250);
  // Exhaustive: block b of row a of A x B blocks is (a - 1) B + b of A B.
  const auto ex = parse_colmap_progress("Matching block [1/3, 3/3] in 6.2s\nMatching block [2/3, 1/3] in 5.9s\n", 120);
  ASSERT_TRUE(ex);
  EXPECT_EQ(ex->done, 4);
  EXPECT_EQ(ex->total, 9);
  const auto map = parse_colmap_progress(
      "Registering image #5 (3)\n  => Image sees 312 / 1104 points\nRegistering image #9 (4)\n", 60);
  ASSERT_TRUE(map);
  EXPECT_EQ(map->done, 4);
  EXPECT_EQ(map->total, 60);
  // A line cut off while COLMAP writes it falls back to the one before.
  const auto cut = parse_colmap_progress("Matching image [7/50] in 0.3s\nMatching image [8/", 50);
  ASSERT_TRUE(cut);
  EXPECT_EQ(cut->done, 7);
}

TEST(ColmapProgress, EtaAtTheSteadyRate) {
  EXPECT_DOUBLE_EQ(eta_seconds({10, 250}, 20.0), 480.0);
  EXPECT_DOUBLE_EQ(eta_seconds({250, 250}, 20.0), 0.0);
  EXPECT_LT(eta_seconds({0, 250}, 20.0), 0.0);
  EXPECT_LT(eta_seconds({3, 0}, 20.0), 0.0);
}

}  // namespace
}  // namespace adf::app
