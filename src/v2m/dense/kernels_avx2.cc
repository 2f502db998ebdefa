// The AVX2 kernel table. Every function below is compiled for AVX2 by the
// target pragma (no -mavx2 on the command line, so nothing else in the
// program — in particular no inline function shared with other translation
// units — can pick up AVX2 instructions). Only called after
// __builtin_cpu_supports("avx2") said yes (simd.cc).
//
// Bit-identity with kernels_generic_inl.h: the same integer operations lane
// by lane — saturating adds where the portable code saturates, wrapping
// 16-bit adds and subtractions where it wraps.
#include "v2m/dense/cost_volume.h"
#include "v2m/dense/kernels.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <cstdlib>

#include <immintrin.h>

#pragma GCC push_options
#pragma GCC target("avx2")

namespace v2m::dense::internal {

namespace generic_avx2 {
#include "v2m/dense/kernels_generic_inl.h"
}  // namespace generic_avx2

namespace {

using namespace generic_avx2;

#define V2M_INLINE inline __attribute__((always_inline))

V2M_INLINE __m256i Load(const void* p) { return _mm256_load_si256(static_cast<const __m256i*>(p)); }
V2M_INLINE __m256i LoadU(const void* p) { return _mm256_loadu_si256(static_cast<const __m256i*>(p)); }
V2M_INLINE void Store(void* p, __m256i v) { _mm256_store_si256(static_cast<__m256i*>(p), v); }
V2M_INLINE void StoreU(void* p, __m256i v) { _mm256_storeu_si256(static_cast<__m256i*>(p), v); }
V2M_INLINE __m128i Load128U(const void* p) { return _mm_loadu_si128(static_cast<const __m128i*>(p)); }
V2M_INLINE void Store128U(void* p, __m128i v) { _mm_storeu_si128(static_cast<__m128i*>(p), v); }

V2M_INLINE std::uint16_t HMin16(__m256i v) {
  const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  return static_cast<std::uint16_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m)) & 0xFFFF);
}

// Lanes j ≥ labels of the last block of `stride` lanes: 0xFFFF, else 0.
__m256i PadMask(int labels, int stride) {
  alignas(32) std::uint16_t lanes[16];
  const int base = stride - 16;
  for (int l = 0; l < 16; ++l) lanes[l] = base + l >= labels ? 0xFFFF : 0;
  return Load(lanes);
}

void SadRow(const std::uint8_t* left, const std::uint8_t* right_rev, int width, int stride, int trunc,
            std::uint8_t* m) {
  const __m256i t = _mm256_set1_epi8(static_cast<char>(trunc));
  const __m128i t128 = _mm256_castsi256_si128(t);
  for (int x = 0; x < width; ++x) {
    const __m256i l = _mm256_set1_epi8(static_cast<char>(left[x]));
    const std::uint8_t* r = right_rev + (width - 1 - x);
    std::uint8_t* out = m + static_cast<std::size_t>(x) * stride;
    int j = 0;
    for (; j + 32 <= stride; j += 32) {
      const __m256i v = LoadU(r + j);
      const __m256i ad = _mm256_or_si256(_mm256_subs_epu8(l, v), _mm256_subs_epu8(v, l));
      StoreU(out + j, _mm256_min_epu8(ad, t));
    }
    if (j < stride) {  // 16 lanes left
      const __m128i l128 = _mm256_castsi256_si128(l);
      const __m128i v = Load128U(r + j);
      const __m128i ad = _mm_or_si128(_mm_subs_epu8(l128, v), _mm_subs_epu8(v, l128));
      Store128U(out + j, _mm_min_epu8(ad, t128));
    }
  }
}

// Hamming distances by nibble planes: popcount(a ^ b) = Σ_p pop4[a_p ^ b_p].
// For a left key k the 16-entry table T_k[b] = pop4[k ^ b] (one of 16
// precomputed vectors) is looked up by vpshufb with the right planes' bytes
// as indices, 32 labels at a time: one shuffle (its load folded) and one add
// per plane and vector, no broadcast or xor. One chunk of up to 32·NB labels
// keeps its NB accumulators in registers (lanes: the labels of the chunk, a
// multiple of 16; a trailing half vector is stored as 16 bytes).
template <int NB>
V2M_INLINE void CensusChunk(const std::uint8_t* left_planes, int width, const std::uint8_t* r, int planes,
                            int plane_len, int lanes, const __m256i* tables, std::uint8_t* out) {
  __m256i acc[NB];
#pragma GCC unroll 8
  for (int b = 0; b < NB; ++b) acc[b] = _mm256_setzero_si256();
#pragma GCC unroll 4
  for (int p = 0; p < planes; ++p) {
    const __m256i t = tables[left_planes[static_cast<std::size_t>(p) * width]];
    const std::uint8_t* rp = r + static_cast<std::size_t>(p) * plane_len;
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) acc[b] = _mm256_add_epi8(acc[b], _mm256_shuffle_epi8(t, LoadU(rp + 32 * b)));
  }
#pragma GCC unroll 8
  for (int b = 0; b < NB; ++b) {
    if (32 * b + 32 <= lanes) StoreU(out + 32 * b, acc[b]);
    else Store128U(out + 32 * b, _mm256_castsi256_si128(acc[b]));
  }
}

// All pixels of a row whose labels fit one chunk of NB vectors (the chunk
// kind is chosen once per row, not per pixel).
template <int NB>
void CensusRowChunk(const std::uint8_t* left_planes, const std::uint8_t* right_planes, int planes, int plane_len,
                    int width, int stride, const __m256i* tables, std::uint8_t* m) {
  for (int x = 0; x < width; ++x)
    CensusChunk<NB>(left_planes + x, width, right_planes + (width - 1 - x), planes, plane_len, stride, tables,
                    m + static_cast<std::size_t>(x) * stride);
}

// Reads up to 16 bytes past the chunk in the right planes, which the layout
// allows (reversed rows are W + stride + 32 long).
void CensusRow(const std::uint64_t*, const std::uint8_t* left_planes, const std::uint64_t*,
               const std::uint8_t* right_planes, int planes, int plane_len, int width, int stride, std::uint8_t* m) {
  const __m256i pop4 = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2, 1, 2, 2, 3, 1, 2,
                                        2, 3, 2, 3, 3, 4);
  const __m256i iota = _mm256_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7,
                                        8, 9, 10, 11, 12, 13, 14, 15);
  __m256i tables[16];
  for (int k = 0; k < 16; ++k)
    tables[k] = _mm256_shuffle_epi8(pop4, _mm256_xor_si256(iota, _mm256_set1_epi8(static_cast<char>(k))));
  if (stride <= 256) {
    switch ((stride + 31) / 32) {
      case 1: return CensusRowChunk<1>(left_planes, right_planes, planes, plane_len, width, stride, tables, m);
      case 2: return CensusRowChunk<2>(left_planes, right_planes, planes, plane_len, width, stride, tables, m);
      case 3: return CensusRowChunk<3>(left_planes, right_planes, planes, plane_len, width, stride, tables, m);
      case 4: return CensusRowChunk<4>(left_planes, right_planes, planes, plane_len, width, stride, tables, m);
      case 5: return CensusRowChunk<5>(left_planes, right_planes, planes, plane_len, width, stride, tables, m);
      case 6: return CensusRowChunk<6>(left_planes, right_planes, planes, plane_len, width, stride, tables, m);
      case 7: return CensusRowChunk<7>(left_planes, right_planes, planes, plane_len, width, stride, tables, m);
      default: return CensusRowChunk<8>(left_planes, right_planes, planes, plane_len, width, stride, tables, m);
    }
  }
  for (int x = 0; x < width; ++x) {
    const std::uint8_t* lp = left_planes + x;
    const std::uint8_t* r = right_planes + (width - 1 - x);
    std::uint8_t* out = m + static_cast<std::size_t>(x) * stride;
    for (int j = 0; j < stride; j += 256) {
      const int lanes = std::min(256, stride - j);
      switch ((lanes + 31) / 32) {
        case 1: CensusChunk<1>(lp, width, r + j, planes, plane_len, lanes, tables, out + j); break;
        case 2: CensusChunk<2>(lp, width, r + j, planes, plane_len, lanes, tables, out + j); break;
        case 3: CensusChunk<3>(lp, width, r + j, planes, plane_len, lanes, tables, out + j); break;
        case 4: CensusChunk<4>(lp, width, r + j, planes, plane_len, lanes, tables, out + j); break;
        case 5: CensusChunk<5>(lp, width, r + j, planes, plane_len, lanes, tables, out + j); break;
        case 6: CensusChunk<6>(lp, width, r + j, planes, plane_len, lanes, tables, out + j); break;
        case 7: CensusChunk<7>(lp, width, r + j, planes, plane_len, lanes, tables, out + j); break;
        default: CensusChunk<8>(lp, width, r + j, planes, plane_len, lanes, tables, out + j); break;
      }
    }
  }
}

void Accumulate(std::uint16_t* acc, const std::uint8_t* add, const std::uint8_t* sub, std::size_t n) {
  std::size_t i = 0;
  if (sub) {
    for (; i + 16 <= n; i += 16) {
      __m256i v = LoadU(acc + i);
      v = _mm256_add_epi16(v, _mm256_cvtepu8_epi16(Load128U(add + i)));
      v = _mm256_sub_epi16(v, _mm256_cvtepu8_epi16(Load128U(sub + i)));
      StoreU(acc + i, v);
    }
  } else {
    for (; i + 16 <= n; i += 16)
      StoreU(acc + i, _mm256_add_epi16(LoadU(acc + i), _mm256_cvtepu8_epi16(Load128U(add + i))));
  }
  if (i < n) GenericAccumulate(acc + i, add + i, sub ? sub + i : nullptr, n - i);
}

V2M_INLINE __m256i Scale(__m256i raw, __m256i a, __m256i b) {
  return _mm256_add_epi16(_mm256_mullo_epi16(raw, a), _mm256_mulhi_epu16(raw, b));
}

void BoxScaleRow(const std::uint16_t* colsum, int width, int stride, int radius, std::uint16_t a, std::uint16_t b,
                 std::uint16_t* raw, std::uint16_t* out) {
  // First pixel as in the portable code (its sums need the clamped window).
  const std::size_t S = static_cast<std::size_t>(stride);
  for (int j = 0; j < stride; ++j) {
    unsigned v = static_cast<unsigned>(radius + 1) * colsum[j];
    for (int u = 1; u <= radius; ++u) v += colsum[static_cast<std::size_t>(std::min(u, width - 1)) * S + j];
    raw[j] = static_cast<std::uint16_t>(v);
    out[j] = Scale16(raw[j], a, b);
  }
  const __m256i va = _mm256_set1_epi16(static_cast<short>(a)), vb = _mm256_set1_epi16(static_cast<short>(b));
  for (int x = 1; x < width; ++x) {
    const std::uint16_t* in = colsum + static_cast<std::size_t>(std::min(x + radius, width - 1)) * S;
    const std::uint16_t* leave = colsum + static_cast<std::size_t>(std::max(x - 1 - radius, 0)) * S;
    std::uint16_t* o = out + static_cast<std::size_t>(x) * S;
    for (int j = 0; j < stride; j += 16) {
      __m256i r = _mm256_add_epi16(Load(raw + j), LoadU(in + j));
      r = _mm256_sub_epi16(r, LoadU(leave + j));
      Store(raw + j, r);
      StoreU(o + j, Scale(r, va, vb));
    }
  }
}

void UpdateBoxScaleRow(std::uint16_t* colsum, const std::uint8_t* add, const std::uint8_t* sub, int width,
                       int stride, int radius, std::uint16_t a, std::uint16_t b, std::uint16_t* raw,
                       std::uint16_t* out) {
  const std::size_t S = static_cast<std::size_t>(stride);
  const int W = width, r = radius;
  auto update = [&](int x) {
    std::uint16_t* c = colsum + static_cast<std::size_t>(x) * S;
    const std::uint8_t* ad = add + static_cast<std::size_t>(x) * S;
    const std::uint8_t* sb = sub + static_cast<std::size_t>(x) * S;
    for (std::size_t j = 0; j < S; j += 16) {
      __m256i v = _mm256_add_epi16(LoadU(c + j), _mm256_cvtepu8_epi16(Load128U(ad + j)));
      StoreU(c + j, _mm256_sub_epi16(v, _mm256_cvtepu8_epi16(Load128U(sb + j))));
    }
  };
  const __m256i va = _mm256_set1_epi16(static_cast<short>(a)), vb = _mm256_set1_epi16(static_cast<short>(b));
  if (r == 1 && W >= 3) {
    // 3-wide box (the census default): the three column sums added
    // directly, no running sum to load and store per label block (the sums
    // are exact: at most 3 · 3 · 255 < 65536).
    update(0), update(1);
    auto box = [&](int x, const std::uint16_t* l, const std::uint16_t* m, const std::uint16_t* rt) {
      std::uint16_t* o = out + static_cast<std::size_t>(x) * S;
      for (std::size_t j = 0; j < S; j += 16)
        StoreU(o + j, Scale(_mm256_add_epi16(_mm256_add_epi16(LoadU(l + j), LoadU(m + j)), LoadU(rt + j)), va, vb));
    };
    box(0, colsum, colsum, colsum + S);  // clamped: column 0 twice
    for (int x = 1; x + 1 < W; ++x) {
      std::uint16_t* c = colsum + static_cast<std::size_t>(x + 1) * S;
      const std::uint8_t* ad = add + static_cast<std::size_t>(x + 1) * S;
      const std::uint8_t* sb = sub + static_cast<std::size_t>(x + 1) * S;
      const std::uint16_t* m = colsum + static_cast<std::size_t>(x) * S;
      std::uint16_t* o = out + static_cast<std::size_t>(x) * S;
      for (std::size_t j = 0; j < S; j += 16) {
        __m256i cn = _mm256_add_epi16(LoadU(c + j), _mm256_cvtepu8_epi16(Load128U(ad + j)));
        cn = _mm256_sub_epi16(cn, _mm256_cvtepu8_epi16(Load128U(sb + j)));
        StoreU(c + j, cn);
        const __m256i rw = _mm256_add_epi16(_mm256_add_epi16(LoadU(m - S + j), LoadU(m + j)), cn);
        StoreU(o + j, Scale(rw, va, vb));
      }
    }
    const std::uint16_t* last = colsum + static_cast<std::size_t>(W - 1) * S;
    box(W - 1, last - S, last, last);  // clamped: column W − 1 twice
    return;
  }
  for (int x = 0; x <= std::min(r, W - 1); ++x) update(x);
  for (int j = 0; j < stride; ++j) {
    unsigned v = static_cast<unsigned>(r + 1) * colsum[j];
    for (int u = 1; u <= r; ++u) v += colsum[static_cast<std::size_t>(std::min(u, W - 1)) * S + j];
    raw[j] = static_cast<std::uint16_t>(v);
    out[j] = Scale16(raw[j], a, b);
  }
  for (int x = 1; x < W; ++x) {
    const int xa = x + r;
    const std::uint16_t* leave = colsum + static_cast<std::size_t>(std::max(x - 1 - r, 0)) * S;
    std::uint16_t* o = out + static_cast<std::size_t>(x) * S;
    if (xa < W) {
      // update the entering column and use it at once
      std::uint16_t* c = colsum + static_cast<std::size_t>(xa) * S;
      const std::uint8_t* ad = add + static_cast<std::size_t>(xa) * S;
      const std::uint8_t* sb = sub + static_cast<std::size_t>(xa) * S;
      for (std::size_t j = 0; j < S; j += 16) {
        __m256i cn = _mm256_add_epi16(LoadU(c + j), _mm256_cvtepu8_epi16(Load128U(ad + j)));
        cn = _mm256_sub_epi16(cn, _mm256_cvtepu8_epi16(Load128U(sb + j)));
        StoreU(c + j, cn);
        const __m256i rw = _mm256_sub_epi16(_mm256_add_epi16(Load(raw + j), cn), LoadU(leave + j));
        Store(raw + j, rw);
        StoreU(o + j, Scale(rw, va, vb));
      }
    } else {
      const std::uint16_t* in = colsum + static_cast<std::size_t>(W - 1) * S;
      for (std::size_t j = 0; j < S; j += 16) {
        const __m256i rw = _mm256_sub_epi16(_mm256_add_epi16(Load(raw + j), LoadU(in + j)), LoadU(leave + j));
        Store(raw + j, rw);
        StoreU(o + j, Scale(rw, va, vb));
      }
    }
  }
}

void ScaleRow(const std::uint8_t* m, std::size_t n, std::uint16_t a, std::uint16_t b, std::uint16_t* out) {
  const __m256i va = _mm256_set1_epi16(static_cast<short>(a)), vb = _mm256_set1_epi16(static_cast<short>(b));
  std::size_t i = 0;
  for (; i + 16 <= n; i += 16) StoreU(out + i, Scale(_mm256_cvtepu8_epi16(Load128U(m + i)), va, vb));
  if (i < n) GenericScaleRow(m + i, n - i, a, b, out + i);
}

// GenericFinishCostRow by blocks: min and sum over the in-frame lanes j ≤ x
// (the block holding x masked), then the out-of-frame lanes j > x filled.
void FinishCostRow(std::uint16_t* row, int width, int labels, int stride) {
  const std::size_t S = static_cast<std::size_t>(stride);
  const int nb = stride / 16;
  const int strip = std::min(width, labels - 1);
  const __m256i idx = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m256i zero = _mm256_setzero_si256(), ones = _mm256_set1_epi16(-1);
  auto widen_add = [&](__m256i sum, __m256i v) {
    return _mm256_add_epi32(sum, _mm256_add_epi32(_mm256_unpacklo_epi16(v, zero), _mm256_unpackhi_epi16(v, zero)));
  };
  for (int x = 0; x < strip; ++x) {
    std::uint16_t* c = row + static_cast<std::size_t>(x) * S;
    const int kx = x / 16;
    __m256i mv = ones, sum = zero;
    for (int k = 0; k < kx; ++k) {
      const __m256i v = LoadU(c + 16 * k);
      mv = _mm256_min_epu16(mv, v);
      sum = widen_add(sum, v);
    }
    const __m256i v = LoadU(c + 16 * kx);
    const __m256i in = _mm256_cmpgt_epi16(_mm256_set1_epi16(static_cast<short>(x - 16 * kx + 1)), idx);  // j ≤ x
    mv = _mm256_min_epu16(mv, _mm256_or_si256(v, _mm256_andnot_si256(in, ones)));
    sum = widen_add(sum, _mm256_and_si256(v, in));
    const __m128i s4 = _mm_add_epi32(_mm256_castsi256_si128(sum), _mm256_extracti128_si256(sum, 1));
    const __m128i s2 = _mm_add_epi32(s4, _mm_unpackhi_epi64(s4, s4));
    const unsigned total = static_cast<unsigned>(_mm_cvtsi128_si32(s2) + _mm_extract_epi32(s2, 1));
    const unsigned best = HMin16(mv);
    // Halfway between the best and the mean in-frame cost (stereo_costs.h).
    const __m256i fill = _mm256_set1_epi16(static_cast<short>((best + total / static_cast<unsigned>(x + 1)) / 2));
    StoreU(c + 16 * kx, _mm256_blendv_epi8(fill, v, in));
    for (int k = kx + 1; k < nb; ++k) StoreU(c + 16 * k, fill);
  }
  if (stride > labels) {
    const __m256i pad = PadMask(labels, stride), maxc = _mm256_set1_epi16(static_cast<short>(kMaxCost));
    for (int x = 0; x < width; ++x) {
      std::uint16_t* c = row + static_cast<std::size_t>(x) * S + (S - 16);
      StoreU(c, _mm256_blendv_epi8(LoadU(c), maxc, pad));
    }
  }
}

// ------------------------------------------------------------------ SGM

template <int P>
struct PixelPaths {
  const std::uint16_t* pred[P];
  std::uint16_t* cur[P];
  __m256i m[P], mp2[P], minv[P];
};

// kWriteBack: the second pass also stores the final sums into the volume.
template <int P, bool kFirst, bool kLast, bool kWriteBack>
V2M_INLINE void SgmBlock(PixelPaths<P>& pp, const std::uint16_t* c, std::uint16_t* sum, std::uint16_t* out, int j,
                         __m256i p1, __m256i pad) {
  const __m256i cv = LoadU(c + j);
  __m256i s = kFirst ? _mm256_setzero_si256() : Load(sum + j);
#pragma GCC unroll 8
  for (int p = 0; p < P; ++p) {
    const std::uint16_t* q = pp.pred[p] + j;
    const __m256i l0 = Load(q);
    const __m256i lm = LoadU(q - 1);
    const __m256i lp = LoadU(q + 1);
    __m256i t = _mm256_min_epu16(l0, _mm256_adds_epu16(_mm256_min_epu16(lm, lp), p1));
    t = _mm256_min_epu16(t, pp.mp2[p]);
    __m256i L = _mm256_add_epi16(_mm256_sub_epi16(t, pp.m[p]), cv);
    if (kLast) L = _mm256_or_si256(L, pad);
    Store(pp.cur[p] + j, L);
    pp.minv[p] = _mm256_min_epu16(pp.minv[p], L);
    s = _mm256_add_epi16(s, L);
  }
  if (kFirst) {
    _mm256_stream_si256(reinterpret_cast<__m256i*>(sum + j), s);
  } else {
    if (kLast) s = _mm256_or_si256(s, pad);
    Store(out + j, s);
    if (kWriteBack) Store(sum + j, s);
  }
}

constexpr int kPrefetchPixels = 6;

// One pixel of a sweep once its predecessors are known: broadcast the
// predecessors' minima, run the label blocks, store the new minima.
// c, sum, out: the pixel's cost, partial-sum and output lanes; ahead: the
// partial sums kPrefetchPixels pixels further in sweep order (nullptr: none).
// kPad: the last block has padding lanes (labels < stride), which must
// come out as 0xFFFF; without them every block takes the same loop.
template <int P, bool kFirst, bool kAdaptive, bool kPad, bool kWriteBack>
V2M_INLINE void SgmPixel(PixelPaths<P>& pp, const SgmRowArgs& a, int i, const std::uint16_t* c, std::uint16_t* sum,
                         std::uint16_t* out, const std::uint16_t* ahead, std::size_t S, int nb, __m256i p1,
                         __m256i p2, __m256i pad) {
  if (!kFirst && ahead) {
    // The partial sums come from DRAM, in an order (descending pixels in
    // the backward sweep) the hardware prefetchers follow badly.
    const char* h = reinterpret_cast<const char*>(ahead);
    for (std::size_t off = 0; off < S * 2; off += 64) _mm_prefetch(h + off, _MM_HINT_T0);
  }
  const __m256i ones = _mm256_set1_epi16(-1);
#pragma GCC unroll 8
  for (int p = 0; p < P; ++p) {
    // m + λ2 ≤ 4094 + 2047: no wrap, as in the portable code.
    pp.m[p] = _mm256_set1_epi16(static_cast<short>(pp.pred[p][S + 1]));
    const __m256i p2p = kAdaptive ? _mm256_set1_epi16(static_cast<short>(a.paths[p].p2 ? a.paths[p].p2[i] : a.p2)) : p2;
    pp.mp2[p] = _mm256_add_epi16(pp.m[p], p2p);
    pp.minv[p] = ones;
  }
  if (kPad) {
    int k = 0;
    for (; k < nb - 1; ++k) SgmBlock<P, kFirst, false, kWriteBack>(pp, c, sum, out, 16 * k, p1, pad);
    SgmBlock<P, kFirst, true, kWriteBack>(pp, c, sum, out, 16 * k, p1, pad);
  } else {
    for (int k = 0; k < nb; ++k) SgmBlock<P, kFirst, false, kWriteBack>(pp, c, sum, out, 16 * k, p1, pad);
  }
#pragma GCC unroll 8
  for (int p = 0; p < P; ++p) pp.cur[p][S + 1] = HMin16(pp.minv[p]);
}

// kRing0: path 0 runs along the row (rx = 1, two slots used in turn) and no
// other path does — the layout the sweeps use; the interior loop then steps
// every pointer by a constant instead of recomputing it per pixel.
template <int P, bool kFirst, bool kAdaptive, bool kRing0, bool kPad, bool kWriteBack = false>
void SgmRowT(const SgmRowArgs& a) {
  const int W = a.width;
  const std::size_t S = static_cast<std::size_t>(a.stride), SS = static_cast<std::size_t>(a.slot_stride);
  const int nb = a.stride / 16;
  const __m256i p1 = _mm256_set1_epi16(static_cast<short>(a.p1));
  const __m256i p2 = _mm256_set1_epi16(static_cast<short>(a.p2));
  const __m256i pad = PadMask(a.labels, a.stride);
  // Pixel i's lanes in the cost, sum and out rows (image x = i or W − 1 − i).
  const std::ptrdiff_t xstep = a.reversed ? -static_cast<std::ptrdiff_t>(S) : static_cast<std::ptrdiff_t>(S);
  const std::ptrdiff_t x0 = a.reversed ? static_cast<std::ptrdiff_t>(W - 1) * static_cast<std::ptrdiff_t>(S) : 0;
  auto ahead_of = [&](int i, const std::uint16_t* sum) -> const std::uint16_t* {
    return !kFirst && i + kPrefetchPixels < W ? sum + kPrefetchPixels * xstep : nullptr;
  };
  PixelPaths<P> pp;
  // Pixels whose predecessor may lie outside the row (|rx| ≤ 2): the
  // general rule; in between, every predecessor is prev + (i − rx) slots.
  auto general = [&](int i) {
#pragma GCC unroll 8
    for (int p = 0; p < P; ++p) {
      const SgmPath& path = a.paths[p];
      const int j = i - path.rx, mask = path.ring ? 1 : -1;
      pp.pred[p] =
          (path.prev && j >= 0 && j < W) ? path.prev + static_cast<std::size_t>(j & mask) * SS : a.zero_slot;
      pp.cur[p] = path.cur + static_cast<std::size_t>(i & mask) * SS;
    }
    const std::ptrdiff_t off = x0 + i * xstep;
    std::uint16_t* sum = a.sum + off;
    SgmPixel<P, kFirst, kAdaptive, kPad, kWriteBack>(pp, a, i, a.cost + off, sum, kFirst ? nullptr : a.out + off, ahead_of(i, sum), S,
                                   nb, p1, p2, pad);
  };
  const int lo = std::min(2, W), hi = std::max(lo, W - 2);
  for (int i = 0; i < lo; ++i) general(i);
  if (kRing0) {
    // Slot pointers of pixel lo, then constant steps (the ring path swaps
    // its two slots).
    const std::uint16_t* pred[P];
    std::uint16_t* cur[P];
    std::size_t pstep[P];
#pragma GCC unroll 8
    for (int p = 0; p < P; ++p) {
      const SgmPath& path = a.paths[p];
      if (p == 0) {
        pred[p] = path.cur + static_cast<std::size_t>((lo - 1) & 1) * SS;
        cur[p] = path.cur + static_cast<std::size_t>(lo & 1) * SS;
        pstep[p] = 0;
      } else {
        pred[p] = path.prev ? path.prev + static_cast<std::size_t>(lo - path.rx) * SS : a.zero_slot;
        cur[p] = path.cur + static_cast<std::size_t>(lo) * SS;
        pstep[p] = path.prev ? SS : 0;
      }
    }
    const std::ptrdiff_t off = x0 + lo * xstep;
    const std::uint16_t* c = a.cost + off;
    std::uint16_t* sum = a.sum + off;
    std::uint16_t* out = kFirst ? nullptr : a.out + off;
    for (int i = lo; i < hi; ++i) {
#pragma GCC unroll 8
      for (int p = 0; p < P; ++p) pp.pred[p] = pred[p], pp.cur[p] = cur[p];
      SgmPixel<P, kFirst, kAdaptive, kPad, kWriteBack>(pp, a, i, c, sum, out, ahead_of(i, sum), S, nb, p1, p2, pad);
      std::uint16_t* t = cur[0];
      cur[0] = const_cast<std::uint16_t*>(pred[0]);
      pred[0] = t;
#pragma GCC unroll 8
      for (int p = 1; p < P; ++p) pred[p] += pstep[p], cur[p] += SS;
      c += xstep, sum += xstep;
      if (!kFirst) out += xstep;
    }
  } else {
    for (int i = lo; i < hi; ++i) general(i);
  }
  for (int i = hi; i < W; ++i) general(i);
  if (kFirst) _mm_sfence();
}

template <int P, bool kRing0, bool kPad>
void SgmRowR(const SgmRowArgs& a) {
  bool adaptive = false;
  for (int p = 0; p < P; ++p) adaptive = adaptive || a.paths[p].p2 != nullptr;
  if (a.first) return adaptive ? SgmRowT<P, true, true, kRing0, kPad>(a) : SgmRowT<P, true, false, kRing0, kPad>(a);
  if (a.write_back)
    return adaptive ? SgmRowT<P, false, true, kRing0, kPad, true>(a) : SgmRowT<P, false, false, kRing0, kPad, true>(a);
  return adaptive ? SgmRowT<P, false, true, kRing0, kPad>(a) : SgmRowT<P, false, false, kRing0, kPad>(a);
}

template <int P>
void SgmRowP(const SgmRowArgs& a) {
  bool ring0 = a.paths[0].ring && a.paths[0].rx == 1 && a.paths[0].ry == 0;
  for (int p = 1; p < P; ++p) ring0 = ring0 && !a.paths[p].ring && a.paths[p].ry > 0;
  if (a.labels < a.stride) return ring0 ? SgmRowR<P, true, true>(a) : SgmRowR<P, false, true>(a);
  return ring0 ? SgmRowR<P, true, false>(a) : SgmRowR<P, false, false>(a);
}

void SgmRow(const SgmRowArgs& a) {
  switch (a.npaths) {
    case 4: return SgmRowP<4>(a);
    case 8: return SgmRowP<8>(a);
    default: return GenericSgmRow(a);
  }
}

// ------------------------------------------------------------------ winners

void WinnerRow(const WinnerRowArgs& a) {
  const int W = a.width, D = a.labels;
  const std::size_t S = static_cast<std::size_t>(a.stride);
  const int nb = a.stride / 16;
  const __m256i pad = PadMask(D, a.stride);
  const __m256i ones = _mm256_set1_epi16(-1);
  // lane indices of every block
  alignas(32) std::int16_t idx_lanes[2048];
  const int nidx = std::min(a.stride, 2048);
  for (int j = 0; j < nidx; ++j) idx_lanes[j] = static_cast<std::int16_t>(j);
  std::uint16_t* rmin = RightMin(a);
  std::int16_t* rarg = RightArg(a);
  const int n = W + a.stride + 32;
  for (int i = 0; i < n; ++i) rmin[i] = 0xFFFF, rarg[i] = 0;
  const bool right = a.right != nullptr && a.stride <= 2048;
  for (int x = 0; x < W; ++x) {
    const std::uint16_t* v = a.row + static_cast<std::size_t>(x) * S;
    // One pass: the minimum, and the right image's running minima.
    __m256i mv = ones;
    std::uint16_t* r = rmin + (W - 1 - x);
    std::int16_t* g = rarg + (W - 1 - x);
    // Block k's values (the last one with its padding lanes raised), then
    // the right image's minima of the same lanes.
    auto block = [&](int k, __m256i w) {
      mv = _mm256_min_epu16(mv, w);
      const __m256i old = LoadU(r + 16 * k);
      const __m256i nm = _mm256_min_epu16(old, w);
      const __m256i keep = _mm256_cmpeq_epi16(nm, old);  // no strict improvement: keep the earlier label
      StoreU(r + 16 * k, nm);
      StoreU(g + 16 * k, _mm256_blendv_epi8(Load(idx_lanes + 16 * k), LoadU(g + 16 * k), keep));
    };
    if (right) {
      for (int k = 0; k < nb - 1; ++k) block(k, LoadU(v + 16 * k));
      block(nb - 1, _mm256_or_si256(LoadU(v + 16 * (nb - 1)), pad));
    } else {
      for (int k = 0; k < nb - 1; ++k) mv = _mm256_min_epu16(mv, LoadU(v + 16 * k));
      mv = _mm256_min_epu16(mv, _mm256_or_si256(LoadU(v + 16 * (nb - 1)), pad));
    }
    const std::uint16_t best = HMin16(mv);
    const __m256i bv = _mm256_set1_epi16(static_cast<short>(best));
    int best_j = 0;
    for (int k = 0; k < nb; ++k) {
      const unsigned mask = static_cast<unsigned>(_mm256_movemask_epi8(_mm256_cmpeq_epi16(LoadU(v + 16 * k), bv)));
      if (mask) {
        best_j = 16 * k + __builtin_ctz(mask) / 2;
        break;
      }
    }
    // Second best over |j − best_j| > 1 (only when asked for): only the
    // blocks holding best_j − 1 … best_j + 1 need the lanes masked.
    std::uint16_t second = 0xFFFF;
    if (a.confidence || a.unique) {
      const int k0 = std::max(best_j - 1, 0) / 16, k1 = std::min(best_j + 1, a.stride - 1) / 16;
      const __m256i lo = _mm256_set1_epi16(static_cast<short>(best_j - 2));
      const __m256i hi = _mm256_set1_epi16(static_cast<short>(best_j + 2));
      __m256i sv = ones;
      for (int k = 0; k < nb; ++k) {
        __m256i w = LoadU(v + 16 * k);
        if (k >= k0 && k <= k1) {
          const __m256i idx = Load(idx_lanes + 16 * k);
          w = _mm256_or_si256(w, _mm256_and_si256(_mm256_cmpgt_epi16(idx, lo), _mm256_cmpgt_epi16(hi, idx)));
        }
        if (k == nb - 1) w = _mm256_or_si256(w, pad);
        sv = _mm256_min_epu16(sv, w);
      }
      second = HMin16(sv);
    }
    WinnerFinish(v, D, best_j, second, a, x);
  }
  if (a.right) {
    if (!right) return GenericWinnerRow(a);
    for (int xr = 0; xr < W; ++xr) a.right[xr] = rarg[W - 1 - xr];
  }
}

// ------------------------------------------------------------------ census planes

// GenericCensusPlanes on 32 pixels at a time: the window rows extended by
// replicated borders (and 32 bytes of slack) once, with the sign bit flipped
// so that one signed comparison tests "neighbour darker than the centre"
// (n < c ⟺ (n ^ 0x80) < (c ^ 0x80) as signed bytes); then per block and
// plane the up to 4 comparisons of its bits.
void CensusPlanes(const std::uint8_t* const* rows, int width, int cw, int ch, std::uint8_t* planes,
                  std::uint8_t* ext) {
  const int hx = cw / 2, hy = ch / 2, W = width;
  const int nbits = cw * ch - 1, nplanes = (nbits + 3) / 4;
  const std::size_t len = static_cast<std::size_t>(W) + cw + 32;
  const __m256i sign = _mm256_set1_epi8(static_cast<char>(0x80));
  for (int v = 0; v < ch; ++v) {
    std::uint8_t* e = ext + static_cast<std::size_t>(v) * len;
    const std::uint8_t* row = rows[v];
    std::memset(e, row[0] ^ 0x80, static_cast<std::size_t>(hx));
    int x = 0;
    for (; x + 32 <= W; x += 32) StoreU(e + hx + x, _mm256_xor_si256(LoadU(row + x), sign));
    for (; x < W; ++x) e[hx + x] = static_cast<std::uint8_t>(row[x] ^ 0x80);
    std::memset(e + hx + W, row[W - 1] ^ 0x80, len - hx - W);
  }
  // Where the neighbour of each bit (raster order without the centre) starts.
  const std::uint8_t* neighbour[64];
  for (int v = 0, k = 0; v < ch; ++v)
    for (int u = -hx; u <= hx; ++u)
      if (u != 0 || v != hy) neighbour[k++] = ext + static_cast<std::size_t>(v) * len + hx + u;
  const __m256i bit[4] = {_mm256_set1_epi8(1), _mm256_set1_epi8(2), _mm256_set1_epi8(4), _mm256_set1_epi8(8)};
  const int full = nbits / 4;  // planes with all 4 bits
  alignas(32) std::uint8_t tail[32];
  for (int x = 0; x < W; x += 32) {
    const __m256i c = LoadU(ext + static_cast<std::size_t>(hy) * len + hx + x);
    auto store = [&](int p, __m256i acc) {
      std::uint8_t* out = planes + static_cast<std::size_t>(p) * W + x;
      if (x + 32 <= W) {
        StoreU(out, acc);
      } else {
        Store(tail, acc);
        std::memcpy(out, tail, static_cast<std::size_t>(W - x));
      }
    };
    for (int p = 0; p < full; ++p) {
      const std::uint8_t* const* nb = neighbour + 4 * p;
      __m256i acc = _mm256_and_si256(_mm256_cmpgt_epi8(c, LoadU(nb[0] + x)), bit[0]);
      acc = _mm256_or_si256(acc, _mm256_and_si256(_mm256_cmpgt_epi8(c, LoadU(nb[1] + x)), bit[1]));
      acc = _mm256_or_si256(acc, _mm256_and_si256(_mm256_cmpgt_epi8(c, LoadU(nb[2] + x)), bit[2]));
      acc = _mm256_or_si256(acc, _mm256_and_si256(_mm256_cmpgt_epi8(c, LoadU(nb[3] + x)), bit[3]));
      store(p, acc);
    }
    if (full < nplanes) {
      __m256i acc = _mm256_setzero_si256();
      for (int k = 4 * full; k < nbits; ++k)
        acc = _mm256_or_si256(acc, _mm256_and_si256(_mm256_cmpgt_epi8(c, LoadU(neighbour[k] + x)), bit[k - 4 * full]));
      store(full, acc);
    }
  }
}

// ------------------------------------------------------------------ median

// The 19-exchange network of GenericMedian9 on 8 pixels at once.
V2M_INLINE void Sort2(__m256& a, __m256& b) {
  const __m256 lo = _mm256_min_ps(b, a), hi = _mm256_max_ps(b, a);
  a = lo, b = hi;
}

V2M_INLINE bool NoZeroByte(std::uint64_t v) {
  return ((v - 0x0101010101010101ull) & ~v & 0x8080808080808080ull) == 0;
}

// 8 pixels x … x + 7 (all 3 rows, 1 ≤ x, x + 9 ≤ W) when some neighbours
// are invalid: invalid values become +∞, a full 9-sorter (25 exchanges) puts
// the n valid ones first, and each lane takes its element (n − 1) / 2 — the
// lower median GenericLowerMedian returns. Invalid centres keep their value.
void MedianBlockMasked(const MedianRowArgs& a, int x) {
  const __m256 inf = _mm256_set1_ps(__builtin_inff());
  const __m256i zero = _mm256_setzero_si256();
  __m256 p[9];
  __m256i count = zero;  // − number of valid values per lane
  for (int k = 0; k < 3; ++k)
    for (int u = 0; u < 3; ++u) {
      const __m128i bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a.valid[k] + x - 1 + u));
      const __m256i valid = _mm256_cmpgt_epi32(_mm256_cvtepu8_epi32(bytes), zero);
      count = _mm256_add_epi32(count, valid);
      p[3 * k + u] = _mm256_blendv_ps(inf, _mm256_loadu_ps(a.src[k] + x - 1 + u), _mm256_castsi256_ps(valid));
    }
  static constexpr int kNet[25][2] = {{0, 1}, {3, 4}, {6, 7}, {1, 2}, {4, 5}, {7, 8}, {0, 1}, {3, 4}, {6, 7},
                                      {0, 3}, {3, 6}, {0, 3}, {1, 4}, {4, 7}, {1, 4}, {2, 5}, {5, 8}, {2, 5},
                                      {1, 3}, {5, 7}, {2, 6}, {4, 6}, {2, 4}, {2, 3}, {5, 6}};
#pragma GCC unroll 25
  for (const auto& e : kNet) Sort2(p[e[0]], p[e[1]]);
  const __m256i index = _mm256_srai_epi32(_mm256_sub_epi32(_mm256_sub_epi32(zero, count), _mm256_set1_epi32(1)), 1);
  __m256 m = p[0];
  for (int i = 1; i <= 4; ++i)
    m = _mm256_blendv_ps(m, p[i], _mm256_castsi256_ps(_mm256_cmpeq_epi32(index, _mm256_set1_epi32(i))));
  const __m128i centre_bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a.valid_centre + x));
  const __m256i centre = _mm256_cmpgt_epi32(_mm256_cvtepu8_epi32(centre_bytes), zero);
  _mm256_storeu_ps(a.out + x, _mm256_blendv_ps(_mm256_loadu_ps(a.out + x), m, _mm256_castsi256_ps(centre)));
}

void MedianRow(const MedianRowArgs& a) {
  const int W = a.width;
  int x = 0;
  if (a.rows == 3 && W >= 10) {
    if (a.valid_centre[0]) GenericMedianPixel(a, 0);
    for (x = 1; x + 9 <= W; x += 8) {
      // All ten columns x − 1 … x + 8 of the three rows valid: the full network.
      bool all = true;
      for (int k = 0; k < 3; ++k) {
        std::uint64_t lo, hi;
        std::memcpy(&lo, a.valid[k] + x - 1, 8);
        std::memcpy(&hi, a.valid[k] + x + 1, 8);
        all = all && NoZeroByte(lo) && NoZeroByte(hi);
      }
      if (!all) {
        MedianBlockMasked(a, x);
        continue;
      }
      __m256 p[9];
      for (int k = 0; k < 3; ++k)
        for (int u = 0; u < 3; ++u) p[3 * k + u] = _mm256_loadu_ps(a.src[k] + x - 1 + u);
      Sort2(p[1], p[2]), Sort2(p[4], p[5]), Sort2(p[7], p[8]);
      Sort2(p[0], p[1]), Sort2(p[3], p[4]), Sort2(p[6], p[7]);
      Sort2(p[1], p[2]), Sort2(p[4], p[5]), Sort2(p[7], p[8]);
      Sort2(p[0], p[3]), Sort2(p[5], p[8]), Sort2(p[4], p[7]);
      Sort2(p[3], p[6]), Sort2(p[1], p[4]), Sort2(p[2], p[5]);
      Sort2(p[4], p[7]), Sort2(p[4], p[2]), Sort2(p[6], p[4]);
      Sort2(p[4], p[2]);
      _mm256_storeu_ps(a.out + x, p[4]);
    }
  }
  for (; x < W; ++x)
    if (a.valid_centre[x]) GenericMedianPixel(a, x);
}

// ------------------------------------------------------------------ penalty statistics

void CostStatsRow(const std::uint16_t* row, int x0, int width, int labels, int stride, std::int16_t* best_j,
                  std::uint32_t* total) {
  const int nb = stride / 16;
  const __m256i pad = PadMask(labels, stride);
  const __m256i zero = _mm256_setzero_si256();
  for (int x = x0; x < width; ++x) {
    const std::uint16_t* c = row + static_cast<std::size_t>(x) * stride;
    __m256i mv = _mm256_set1_epi16(-1), sum = zero;
    for (int k = 0; k < nb; ++k) {
      __m256i v = LoadU(c + 16 * k);
      if (k == nb - 1) v = _mm256_andnot_si256(pad, v);  // padding lanes add 0 …
      sum = _mm256_add_epi32(sum, _mm256_add_epi32(_mm256_unpacklo_epi16(v, zero), _mm256_unpackhi_epi16(v, zero)));
      if (k == nb - 1) v = _mm256_or_si256(pad, v);  // … and never win
      mv = _mm256_min_epu16(mv, v);
    }
    const __m128i s4 = _mm_add_epi32(_mm256_castsi256_si128(sum), _mm256_extracti128_si256(sum, 1));
    const __m128i s2 = _mm_add_epi32(s4, _mm_unpackhi_epi64(s4, s4));
    total[x] = static_cast<std::uint32_t>(_mm_cvtsi128_si32(s2) + _mm_extract_epi32(s2, 1));
    const __m256i bv = _mm256_set1_epi16(static_cast<short>(HMin16(mv)));
    int j = 0;
    for (int k = 0; k < nb; ++k) {
      const unsigned mask = static_cast<unsigned>(_mm256_movemask_epi8(_mm256_cmpeq_epi16(LoadU(c + 16 * k), bv)));
      if (mask) {
        j = 16 * k + __builtin_ctz(mask) / 2;
        break;
      }
    }
    best_j[x] = static_cast<std::int16_t>(j);
  }
}

}  // namespace

const Kernels& Avx2Kernels() {
  static const Kernels table{SimdLevel::kAvx2,   SadRow,               CensusRow, Accumulate,
                             BoxScaleRow,        UpdateBoxScaleRow,    CensusPlanes,
                             ScaleRow,           FinishCostRow, SgmRow,    WinnerRow,
                             MedianRow,          CostStatsRow};
  return table;
}

}  // namespace v2m::dense::internal

#pragma GCC pop_options
