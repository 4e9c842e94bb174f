#pragma once
// The training forward's activations (RadianceField::forward keeps them for backward). Only
// training includes this header; the renderers and later stages never need it.
#include <cstdint>
#include <vector>

#include "adf/field/aligned_allocator.h"
#include "adf/field/field_config.h"

namespace adf::field {

// Activations kept by forward() for backward(): about 262 floats (1 KB) per sample with the
// default config, plus two blocks of scratch. Allocate once (reserve) and reuse.
class Workspace {
 public:
  Workspace() = default;
  // Grows the storage to hold n samples for this layout; no-op when large enough.
  void reserve(const FieldConfig& config, const ParamLayout& layout, std::int64_t n);
  std::int64_t n_samples() const { return n_samples_; }

 private:
  friend class RadianceField;
  std::vector<float, AlignedAllocator<float>> acts_;     // [block][row][kBlockSize]
  std::vector<float, AlignedAllocator<float>> scratch_;  // 2 x max_width rows, one block
  std::int64_t block_floats_ = 0;
  std::int64_t capacity_blocks_ = 0;
  std::int64_t n_samples_ = 0;
};

}  // namespace adf::field
