#pragma once
// How far a running COLMAP step is, read from the lines it logs (COLMAP 3.8):
//   feature_extractor    "Processed file [k/n]"
//   sequential_matcher   "Matching image [k/n] in 0.35s"
//   exhaustive_matcher   "Matching block [a/A, b/B] in 6.2s"   (block b of row a: (a-1) B + b of A B)
//   mapper               "Registering image #17 (k)"           (k photos registered so far, of n_photos)
// `adf pose` polls its log and shows "k of n" with an ETA.
#include <optional>
#include <string_view>

namespace adf::app {

struct ColmapProgress {
  long done = 0;
  long total = 0;
};

// The latest progress line in `log_text` (what the step wrote so far); nullopt before its first.
// n_photos: the mapper's total.
std::optional<ColmapProgress> parse_colmap_progress(std::string_view log_text, long n_photos);

// Seconds left at a steady rate: elapsed * (total - done) / done; negative when unknown.
double eta_seconds(const ColmapProgress& p, double elapsed_seconds);

}  // namespace adf::app
