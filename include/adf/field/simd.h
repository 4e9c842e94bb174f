#pragma once
// Float SIMD wrapper so the field kernels read like scalar code (Embree's vfloat idea).
//
// Three implementations with one interface, kLanes floats wide:
//  - AVX-512F (__m512, 16 lanes), chosen when the compiler targets it (-march=native on a CPU
//    that has it); ADF_FIELD_NO_AVX512 skips it;
//  - AVX2 + FMA (__m256, 8 lanes), chosen when the compiler targets them;
//  - a portable one over float[8] that compilers auto-vectorise, chosen elsewhere or when
//    ADF_FIELD_PORTABLE is defined (build with -DCMAKE_CXX_FLAGS=-DADF_FIELD_PORTABLE to test it).
// The lane count changes the summation order of the MLP weight gradients (kLanes partial sums
// per weight), so results are bit-identical on one build, not across builds.
// Loads and stores are unaligned-safe; the field's buffers are 64-byte aligned anyway
// (aligned_allocator.h).
#include <cstddef>

#if defined(__AVX512F__) && !defined(ADF_FIELD_PORTABLE) && !defined(ADF_FIELD_NO_AVX512)
#define ADF_FIELD_SIMD_AVX512 1
#define ADF_FIELD_SIMD_AVX2 0
#include <immintrin.h>
#elif defined(__AVX2__) && defined(__FMA__) && !defined(ADF_FIELD_PORTABLE)
#define ADF_FIELD_SIMD_AVX512 0
#define ADF_FIELD_SIMD_AVX2 1
#include <immintrin.h>
#else
#define ADF_FIELD_SIMD_AVX512 0
#define ADF_FIELD_SIMD_AVX2 0
#endif

namespace adf::field {

inline constexpr int kLanes = ADF_FIELD_SIMD_AVX512 ? 16 : 8;

#if ADF_FIELD_SIMD_AVX512

struct VFloat {
  __m512 v;
  static VFloat zero() { return {_mm512_setzero_ps()}; }
  static VFloat broadcast(float x) { return {_mm512_set1_ps(x)}; }
  static VFloat load(const float* p) { return {_mm512_loadu_ps(p)}; }
  void store(float* p) const { _mm512_storeu_ps(p, v); }
  friend VFloat operator+(VFloat a, VFloat b) { return {_mm512_add_ps(a.v, b.v)}; }
  friend VFloat operator-(VFloat a, VFloat b) { return {_mm512_sub_ps(a.v, b.v)}; }
  friend VFloat operator*(VFloat a, VFloat b) { return {_mm512_mul_ps(a.v, b.v)}; }
  VFloat& operator+=(VFloat b) { v = _mm512_add_ps(v, b.v); return *this; }
  // a * b + c
  friend VFloat fma(VFloat a, VFloat b, VFloat c) { return {_mm512_fmadd_ps(a.v, b.v, c.v)}; }
  friend VFloat max(VFloat a, VFloat b) { return {_mm512_maskz_max_ps(0xFFFF, a.v, b.v)}; }
  friend VFloat min(VFloat a, VFloat b) { return {_mm512_maskz_min_ps(0xFFFF, a.v, b.v)}; }
  // d where h > 0, else 0: the ReLU backward given the post-activation value h.
  friend VFloat relu_backward(VFloat d, VFloat h) {
    return {_mm512_maskz_mov_ps(_mm512_cmp_ps_mask(h.v, _mm512_setzero_ps(), _CMP_GT_OQ), d.v)};
  }
  // Not _mm512_reduce_add_ps: GCC 12's intrinsics that pass _mm512_undefined_ps() trip
  // -Wuninitialized (so do max/min above, hence their zero-masked forms).
  friend float hsum(VFloat a) {
    alignas(64) float lanes[16];
    _mm512_store_ps(lanes, a.v);
    float s = 0.0f;
    for (float x : lanes) s += x;
    return s;
  }
};

#elif ADF_FIELD_SIMD_AVX2

struct VFloat {
  __m256 v;
  static VFloat zero() { return {_mm256_setzero_ps()}; }
  static VFloat broadcast(float x) { return {_mm256_set1_ps(x)}; }
  static VFloat load(const float* p) { return {_mm256_loadu_ps(p)}; }
  void store(float* p) const { _mm256_storeu_ps(p, v); }
  friend VFloat operator+(VFloat a, VFloat b) { return {_mm256_add_ps(a.v, b.v)}; }
  friend VFloat operator-(VFloat a, VFloat b) { return {_mm256_sub_ps(a.v, b.v)}; }
  friend VFloat operator*(VFloat a, VFloat b) { return {_mm256_mul_ps(a.v, b.v)}; }
  VFloat& operator+=(VFloat b) { v = _mm256_add_ps(v, b.v); return *this; }
  // a * b + c
  friend VFloat fma(VFloat a, VFloat b, VFloat c) { return {_mm256_fmadd_ps(a.v, b.v, c.v)}; }
  friend VFloat max(VFloat a, VFloat b) { return {_mm256_max_ps(a.v, b.v)}; }
  friend VFloat min(VFloat a, VFloat b) { return {_mm256_min_ps(a.v, b.v)}; }
  // d where h > 0, else 0: the ReLU backward given the post-activation value h.
  friend VFloat relu_backward(VFloat d, VFloat h) {
    return {_mm256_and_ps(d.v, _mm256_cmp_ps(h.v, _mm256_setzero_ps(), _CMP_GT_OQ))};
  }
  friend float hsum(VFloat a) {
    const __m128 s = _mm_add_ps(_mm256_castps256_ps128(a.v), _mm256_extractf128_ps(a.v, 1));
    const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
    return _mm_cvtss_f32(_mm_add_ss(t, _mm_movehdup_ps(t)));
  }
};

#else

struct VFloat {
  float v[kLanes];
  static VFloat zero() { return broadcast(0.0f); }
  static VFloat broadcast(float x) {
    VFloat r;
    for (int i = 0; i < kLanes; ++i) r.v[i] = x;
    return r;
  }
  static VFloat load(const float* p) {
    VFloat r;
    for (int i = 0; i < kLanes; ++i) r.v[i] = p[i];
    return r;
  }
  void store(float* p) const {
    for (int i = 0; i < kLanes; ++i) p[i] = v[i];
  }
  friend VFloat operator+(VFloat a, VFloat b) {
    for (int i = 0; i < kLanes; ++i) a.v[i] += b.v[i];
    return a;
  }
  friend VFloat operator-(VFloat a, VFloat b) {
    for (int i = 0; i < kLanes; ++i) a.v[i] -= b.v[i];
    return a;
  }
  friend VFloat operator*(VFloat a, VFloat b) {
    for (int i = 0; i < kLanes; ++i) a.v[i] *= b.v[i];
    return a;
  }
  VFloat& operator+=(VFloat b) {
    for (int i = 0; i < kLanes; ++i) v[i] += b.v[i];
    return *this;
  }
  friend VFloat fma(VFloat a, VFloat b, VFloat c) {
    for (int i = 0; i < kLanes; ++i) c.v[i] = a.v[i] * b.v[i] + c.v[i];
    return c;
  }
  friend VFloat max(VFloat a, VFloat b) {
    for (int i = 0; i < kLanes; ++i) a.v[i] = a.v[i] > b.v[i] ? a.v[i] : b.v[i];
    return a;
  }
  friend VFloat min(VFloat a, VFloat b) {
    for (int i = 0; i < kLanes; ++i) a.v[i] = a.v[i] < b.v[i] ? a.v[i] : b.v[i];
    return a;
  }
  friend VFloat relu_backward(VFloat d, VFloat h) {
    for (int i = 0; i < kLanes; ++i) d.v[i] = h.v[i] > 0.0f ? d.v[i] : 0.0f;
    return d;
  }
  friend float hsum(VFloat a) {
    float s = 0.0f;
    for (int i = 0; i < kLanes; ++i) s += a.v[i];
    return s;
  }
};

#endif

}  // namespace adf::field

