// Internal: the portable kernels, written as plain loops. This file is
// included inside a namespace by kernels_scalar.cc (baseline x86-64) and by
// kernels_avx2.cc (after `#pragma GCC target("avx2")`, where the compiler may
// vectorise the loops with AVX2), so it has no #include of its own and every
// function is `static`-like by namespace. The AVX2 file replaces the hottest
// kernels with intrinsics; the others are shared. All arithmetic is integer
// (modulo 2^16 where SIMD lanes wrap) or IEEE float in a fixed order, so both
// compilations give identical results.
//
// Needs, before inclusion: <algorithm>, <cstdint>, <cstring>, "kernels.h",
// "cost_volume.h".

inline std::uint16_t SatAdd16(std::uint16_t a, std::uint16_t b) {
  const unsigned s = static_cast<unsigned>(a) + b;
  return static_cast<std::uint16_t>(s > 0xFFFFu ? 0xFFFFu : s);
}

inline std::uint16_t Scale16(std::uint16_t raw, std::uint16_t a, std::uint16_t b) {
  return static_cast<std::uint16_t>(static_cast<unsigned>(raw) * a + ((static_cast<unsigned>(raw) * b) >> 16));
}

inline void GenericSadRow(const std::uint8_t* left, const std::uint8_t* right_rev, int width, int stride, int trunc,
                          std::uint8_t* m) {
  for (int x = 0; x < width; ++x) {
    const int l = left[x];
    const std::uint8_t* r = right_rev + (width - 1 - x);
    std::uint8_t* out = m + static_cast<std::size_t>(x) * stride;
    for (int j = 0; j < stride; ++j) {
      const int diff = l > r[j] ? l - r[j] : r[j] - l;
      out[j] = static_cast<std::uint8_t>(diff < trunc ? diff : trunc);
    }
  }
}

inline void GenericCensusRow(const std::uint64_t* left, const std::uint8_t*, const std::uint64_t* right_rev,
                             const std::uint8_t*, int, int, int width, int stride, std::uint8_t* m) {
  for (int x = 0; x < width; ++x) {
    const std::uint64_t l = left[x];
    const std::uint64_t* r = right_rev + (width - 1 - x);
    std::uint8_t* out = m + static_cast<std::size_t>(x) * stride;
    for (int j = 0; j < stride; ++j) out[j] = static_cast<std::uint8_t>(__builtin_popcountll(l ^ r[j]));
  }
}

inline void GenericAccumulate(std::uint16_t* acc, const std::uint8_t* add, const std::uint8_t* sub, std::size_t n) {
  if (sub) {
    for (std::size_t i = 0; i < n; ++i) acc[i] = static_cast<std::uint16_t>(acc[i] + add[i] - sub[i]);
  } else {
    for (std::size_t i = 0; i < n; ++i) acc[i] = static_cast<std::uint16_t>(acc[i] + add[i]);
  }
}

inline void GenericBoxScaleRow(const std::uint16_t* colsum, int width, int stride, int radius, std::uint16_t a,
                               std::uint16_t b, std::uint16_t* raw, std::uint16_t* out) {
  const std::size_t S = static_cast<std::size_t>(stride);
  for (int j = 0; j < stride; ++j) {
    unsigned v = static_cast<unsigned>(radius + 1) * colsum[j];
    for (int u = 1; u <= radius; ++u) v += colsum[static_cast<std::size_t>(std::min(u, width - 1)) * S + j];
    raw[j] = static_cast<std::uint16_t>(v);
    out[j] = Scale16(raw[j], a, b);
  }
  for (int x = 1; x < width; ++x) {
    const std::uint16_t* in = colsum + static_cast<std::size_t>(std::min(x + radius, width - 1)) * S;
    const std::uint16_t* leave = colsum + static_cast<std::size_t>(std::max(x - 1 - radius, 0)) * S;
    std::uint16_t* o = out + static_cast<std::size_t>(x) * S;
    for (int j = 0; j < stride; ++j) {
      raw[j] = static_cast<std::uint16_t>(raw[j] + in[j] - leave[j]);
      o[j] = Scale16(raw[j], a, b);
    }
  }
}

inline void GenericUpdateBoxScaleRow(std::uint16_t* colsum, const std::uint8_t* add, const std::uint8_t* sub,
                                     int width, int stride, int radius, std::uint16_t a, std::uint16_t b,
                                     std::uint16_t* raw, std::uint16_t* out) {
  GenericAccumulate(colsum, add, sub, static_cast<std::size_t>(width) * stride);
  GenericBoxScaleRow(colsum, width, stride, radius, a, b, raw, out);
}

inline void GenericCensusPlanes(const std::uint8_t* const* rows, int width, int cw, int ch, std::uint8_t* planes,
                                std::uint8_t* ext) {
  const int hx = cw / 2, hy = ch / 2, W = width;
  const int nplanes = (cw * ch - 1 + 3) / 4;
  std::memset(planes, 0, static_cast<std::size_t>(nplanes) * W);
  const std::uint8_t* centre = rows[hy];
  int bit = 0;
  for (int v = 0; v < ch; ++v) {
    const std::uint8_t* row = rows[v];
    for (int i = 0; i < hx; ++i) ext[i] = row[0], ext[W + hx + i] = row[W - 1];
    std::memcpy(ext + hx, row, static_cast<std::size_t>(W));
    for (int u = -hx; u <= hx; ++u) {
      if (u == 0 && v == hy) continue;
      std::uint8_t* plane = planes + static_cast<std::size_t>(bit / 4) * W;
      const std::uint8_t one = static_cast<std::uint8_t>(1u << (bit % 4));
      const std::uint8_t* n = ext + hx + u;
      for (int x = 0; x < W; ++x) plane[x] = static_cast<std::uint8_t>(plane[x] | (n[x] < centre[x] ? one : 0));
      ++bit;
    }
  }
}

inline void GenericScaleRow(const std::uint8_t* m, std::size_t n, std::uint16_t a, std::uint16_t b,
                            std::uint16_t* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = Scale16(m[i], a, b);
}

inline void GenericFinishCostRow(std::uint16_t* row, int width, int labels, int stride) {
  const std::size_t S = static_cast<std::size_t>(stride);
  const int strip = std::min(width, labels - 1);
  for (int x = 0; x < strip; ++x) {
    std::uint16_t* c = row + static_cast<std::size_t>(x) * S;
    std::uint16_t best = c[0];
    unsigned total = c[0];
    for (int j = 1; j <= x; ++j) best = std::min(best, c[j]), total += c[j];
    // Halfway between the best and the mean in-frame cost (stereo_costs.h).
    const std::uint16_t fill = static_cast<std::uint16_t>((best + total / static_cast<unsigned>(x + 1)) / 2);
    for (int j = x + 1; j < labels; ++j) c[j] = fill;
  }
  if (stride > labels)
    for (int x = 0; x < width; ++x) {
      std::uint16_t* c = row + static_cast<std::size_t>(x) * S;
      for (int j = labels; j < stride; ++j) c[j] = static_cast<std::uint16_t>(kMaxCost);
    }
}

inline void GenericSgmRow(const SgmRowArgs& a) {
  const int W = a.width, D = a.labels;
  const std::size_t S = static_cast<std::size_t>(a.stride), SS = static_cast<std::size_t>(a.slot_stride);
  const int P = a.npaths;
  const std::uint16_t* pred[8];
  std::uint16_t* cur[8];
  std::uint16_t mprev[8], mp2[8], minv[8];
  for (int i = 0; i < W; ++i) {
    const int x = a.reversed ? W - 1 - i : i;
    const std::uint16_t* c = a.cost + static_cast<std::size_t>(x) * S;
    std::uint16_t* sum = a.sum + static_cast<std::size_t>(x) * S;
    std::uint16_t* out = a.out ? a.out + static_cast<std::size_t>(x) * S : nullptr;
    for (int p = 0; p < P; ++p) {
      const SgmPath& path = a.paths[p];
      const int j = i - path.rx;
      const int mask = path.ring ? 1 : -1;
      pred[p] = (path.prev && j >= 0 && j < W) ? path.prev + static_cast<std::size_t>(j & mask) * SS : a.zero_slot;
      mprev[p] = pred[p][S + 1];
      const std::uint16_t p2 = path.p2 ? path.p2[i] : a.p2;
      mp2[p] = static_cast<std::uint16_t>(mprev[p] + p2);
      cur[p] = path.cur + static_cast<std::size_t>(i & mask) * SS;
      minv[p] = 0xFFFF;
    }
    for (std::size_t d = 0; d < S; ++d) {
      std::uint16_t s = a.first ? 0 : sum[d];
      for (int p = 0; p < P; ++p) {
        const std::uint16_t* q = pred[p];
        std::uint16_t t = std::min(q[d], SatAdd16(std::min(q[d - 1], q[d + 1]), a.p1));
        t = std::min(t, mp2[p]);
        std::uint16_t L = static_cast<std::uint16_t>(t - mprev[p] + c[d]);
        if (static_cast<int>(d) >= D) L = 0xFFFF;
        cur[p][d] = L;
        minv[p] = std::min(minv[p], L);
        s = static_cast<std::uint16_t>(s + L);
      }
      if (a.first) {
        sum[d] = s;
      } else {
        if (static_cast<int>(d) >= D) s = 0xFFFF;
        out[d] = s;
        if (a.write_back) sum[d] = s;
      }
    }
    for (int p = 0; p < P; ++p) cur[p][S + 1] = minv[p];
  }
}

// Shared by both tables: the per-pixel part after the label scans. best =
// v[best_j] is the minimum, second the minimum over |j − best_j| > 1 (0xFFFF
// when there is no such label).
inline void WinnerFinish(const std::uint16_t* v, int labels, int best_j, std::uint16_t second,
                         const WinnerRowArgs& a, int x) {
  const std::uint16_t best = v[best_j];
  a.left[x] = static_cast<std::int16_t>(best_j);
  if (a.unique) a.unique[x] = static_cast<unsigned>(second) * static_cast<unsigned>(100 - a.uniqueness) >=
                              static_cast<unsigned>(best) * 100u;
  if (a.confidence) {
    float conf = 1.f;
    if (second != 0xFFFF) conf = second == 0 ? 0.f : static_cast<float>(second - best) / static_cast<float>(second);
    a.confidence[x] = conf;
  }
  if (a.left_sub) {
    float j = static_cast<float>(best_j);
    if (a.subpixel && best_j > 0 && best_j < labels - 1) {
      const int cm = v[best_j - 1], cp = v[best_j + 1];
      const int denom = cm + cp - 2 * static_cast<int>(best);
      if (denom > 0) j += static_cast<float>(cm - cp) / static_cast<float>(2 * denom);
    }
    a.left_sub[x] = j;
  }
}

// scratch layout: rmin[W + stride + 32] then rarg (int16) [W + stride + 32].
inline std::uint16_t* RightMin(const WinnerRowArgs& a) { return a.scratch; }
inline std::int16_t* RightArg(const WinnerRowArgs& a) {
  return reinterpret_cast<std::int16_t*>(a.scratch + a.width + a.stride + 32);
}

inline void GenericWinnerRow(const WinnerRowArgs& a) {
  const int W = a.width, D = a.labels;
  const std::size_t S = static_cast<std::size_t>(a.stride);
  std::uint16_t* rmin = RightMin(a);
  std::int16_t* rarg = RightArg(a);
  for (int i = 0; i < W + a.stride + 32; ++i) rmin[i] = 0xFFFF, rarg[i] = 0;
  for (int x = 0; x < W; ++x) {
    const std::uint16_t* v = a.row + static_cast<std::size_t>(x) * S;
    std::uint16_t best = v[0];
    for (int j = 1; j < D; ++j) best = std::min(best, v[j]);
    int best_j = 0;
    while (v[best_j] != best) ++best_j;
    std::uint16_t second = 0xFFFF;
    if (a.confidence || a.unique)
      for (int j = 0; j < D; ++j)
        if (j < best_j - 1 || j > best_j + 1) second = std::min(second, v[j]);
    WinnerFinish(v, D, best_j, second, a, x);
    if (a.right) {
      std::uint16_t* r = rmin + (W - 1 - x);
      std::int16_t* g = rarg + (W - 1 - x);
      for (int j = 0; j < D; ++j)
        if (v[j] < r[j]) r[j] = v[j], g[j] = static_cast<std::int16_t>(j);
    }
  }
  if (a.right)
    for (int xr = 0; xr < W; ++xr) a.right[xr] = rarg[W - 1 - xr];
}

inline void MedianSort2(float& a, float& b) {
  // lo = std::min(a, b), hi = std::max(a, b), written as the SIMD min/max do
  // them (minps(b, a) = b < a ? b : a), so both tables agree on every input.
  const float lo = b < a ? b : a, hi = b > a ? b : a;
  a = lo, b = hi;
}

// The median of 9 values (Paeth's 19 compare-exchange network).
inline float GenericMedian9(float* p) {
  MedianSort2(p[1], p[2]), MedianSort2(p[4], p[5]), MedianSort2(p[7], p[8]);
  MedianSort2(p[0], p[1]), MedianSort2(p[3], p[4]), MedianSort2(p[6], p[7]);
  MedianSort2(p[1], p[2]), MedianSort2(p[4], p[5]), MedianSort2(p[7], p[8]);
  MedianSort2(p[0], p[3]), MedianSort2(p[5], p[8]), MedianSort2(p[4], p[7]);
  MedianSort2(p[3], p[6]), MedianSort2(p[1], p[4]), MedianSort2(p[2], p[5]);
  MedianSort2(p[4], p[7]), MedianSort2(p[4], p[2]), MedianSort2(p[6], p[4]);
  MedianSort2(p[4], p[2]);
  return p[4];
}

// The lower median of n ≤ 9 values (insertion sort).
inline float GenericLowerMedian(float* v, int n) {
  for (int i = 1; i < n; ++i) {
    const float t = v[i];
    int j = i - 1;
    while (j >= 0 && v[j] > t) v[j + 1] = v[j], --j;
    v[j + 1] = t;
  }
  return v[(n - 1) / 2];
}

inline void GenericMedianPixel(const MedianRowArgs& a, int x) {
  const int W = a.width;
  const int xa = x > 0 ? x - 1 : 0, xb = x + 1 < W ? x + 1 : W - 1;
  float v[9];
  int n = 0;
  for (int k = 0; k < a.rows; ++k)
    for (int u = xa; u <= xb; ++u)
      if (a.valid[k][u]) v[n++] = a.src[k][u];
  a.out[x] = n == 9 ? GenericMedian9(v) : GenericLowerMedian(v, n);
}

inline void GenericMedianRow(const MedianRowArgs& a) {
  for (int x = 0; x < a.width; ++x)
    if (a.valid_centre[x]) GenericMedianPixel(a, x);
}

inline void GenericCostStatsRow(const std::uint16_t* row, int x0, int width, int labels, int stride,
                                std::int16_t* best_j, std::uint32_t* total) {
  for (int x = x0; x < width; ++x) {
    const std::uint16_t* c = row + static_cast<std::size_t>(x) * stride;
    int j = 0;
    std::uint16_t best = c[0];
    std::uint32_t t = c[0];
    for (int i = 1; i < labels; ++i) {
      t += c[i];
      if (c[i] < best) best = c[i], j = i;
    }
    best_j[x] = static_cast<std::int16_t>(j);
    total[x] = t;
  }
}
