#include "v2m/dense/volume_optimiser.h"

#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/dense/dp.h"
#include "v2m/dense/sgm.h"

#include <algorithm>
#include <cmath>

namespace v2m::dense {

namespace {

LabelMap Empty(int W, int H) {
  LabelMap m;
  m.width = W, m.height = H;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  m.label.assign(n, -1);
  m.fractional.assign(n, 0.f);
  m.confidence.assign(n, 0.f);
  return m;
}

// Parabola through (j−1, j, j+1) of a cost curve; 0 when j is an end label or
// the curve is not convex there.
template <typename T>
float ParabolaOffset(const T* c, int j, int labels) {
  if (j <= 0 || j >= labels - 1) return 0.f;
  const double cm = c[j - 1], c0 = c[j], cp = c[j + 1];
  const double den = cm + cp - 2 * c0;
  if (!(den > 0)) return 0.f;
  return static_cast<float>(std::clamp((cm - cp) / (2 * den), -0.5, 0.5));
}

// Equiangular (V) fit through c[0], c[1], c[2] with c[1] the minimum: the
// sub-pixel model of L1 costs such as SAD.
inline float EquiangularOffset(const std::uint16_t* c) {
  const double cm = c[0], c0 = c[1], cp = c[2];
  const double den = 2 * (std::max(cm, cp) - c0);
  if (!(den > 0)) return 0.f;
  return static_cast<float>(std::clamp((cm - cp) / den, -0.5, 0.5));
}

// Best and second best (|j − best| > 1) of one curve.
// (Minimum first, then its first index: both loops vectorise, unlike a
// running argmin.)
template <typename T>
void BestTwo(const T* c, int labels, int* best, double* best_cost, double* second) {
  T m = c[0];
  for (int j = 1; j < labels; ++j) m = std::min(m, c[j]);
  int b = 0;
  while (c[b] != m) ++b;
  T s = std::numeric_limits<T>::max();
  for (int j = 0; j < b - 1; ++j) s = std::min(s, c[j]);
  for (int j = b + 2; j < labels; ++j) s = std::min(s, c[j]);
  *best = b, *best_cost = m;
  *second = b - 1 > 0 || b + 2 < labels ? static_cast<double>(s) : std::numeric_limits<double>::infinity();
}

float Confidence(double best, double second) {
  if (!std::isfinite(second) || second <= 0) return 0.f;
  return static_cast<float>(std::clamp(1 - best / second, 0.0, 1.0));
}

// Label, sub-pixel position and confidence of pixel i at label j on `curve`
// (`labels` values); the pixel keeps no label when data_cost, its data cost
// at j, is ∞. second: the curve's best cost at |j' − argmin| > 1 (BestTwo).
// Returns whether the pixel got the label.
template <typename T>
bool Finish(std::uint16_t data_cost, std::size_t i, int j, const T* curve, int labels, double second, bool subpixel,
            LabelMap& m) {
  if (data_cost >= kMaxCost) return false;
  m.label[i] = static_cast<std::int16_t>(j);
  m.fractional[i] = j + (subpixel ? ParabolaOffset(curve, j, labels) : 0.f);
  m.confidence[i] = Confidence(curve[j], second);
  return true;
}

}  // namespace

LabelMap WinnerTakesAll(const CostVolume& volume, bool subpixel) {
  return WinnerTakesAll(FullVolumeCosts(volume), subpixel);
}

LabelMap WinnerTakesAll(const StoredCosts& volume, bool subpixel) {
  LabelMap m = Empty(volume.width(), volume.height());
  const int stride = volume.stride();
  ParallelFor(0, volume.height(), [&](std::int64_t y0, std::int64_t y1) {
    auto reader = volume.Rows(static_cast<int>(y0), static_cast<int>(y1), true);
    for (int y = static_cast<int>(y0); y < y1; ++y) {
      const std::uint16_t* row = reader->Next();
      for (int x = 0; x < volume.width(); ++x) {
        const std::uint16_t* c = row + static_cast<std::size_t>(x) * stride;
        int b;
        double best, second;
        BestTwo(c, volume.labels(), &b, &best, &second);
        Finish(c[b], static_cast<std::size_t>(y) * m.width + x, b, c, volume.labels(), second, subpixel, m);
      }
    }
  });
  return m;
}

VolumePenalties AutoVolumePenalties(const CostVolume& volume, const LabelMap& wta, double factor, double quantile,
                                    double ratio) {
  return AutoVolumePenalties(FullVolumeCosts(volume), wta, factor, quantile, ratio);
}

VolumePenalties AutoVolumePenalties(const StoredCosts& volume, const LabelMap& wta, double factor, double quantile,
                                    double ratio) {
  std::vector<int> c1;
  auto reader = volume.Rows(0, volume.height(), true);
  const int stride = volume.stride();
  for (int y = 0; y < volume.height(); ++y) {
    const std::uint16_t* row = reader->Next();
    for (int x = 0; x < volume.width(); ++x) {
      const int j = wta.label[static_cast<std::size_t>(y) * volume.width() + x];
      if (j <= 0 || j >= volume.labels() - 1) continue;
      const std::uint16_t* c = row + static_cast<std::size_t>(x) * stride;
      if (c[j - 1] >= kMaxCost || c[j + 1] >= kMaxCost) continue;
      c1.push_back(std::abs(c[j] - c[j - 1]) + std::abs(c[j] - c[j + 1]));
    }
  }
  VolumePenalties p;
  p.samples = static_cast<long long>(c1.size());
  if (c1.empty()) {
    V2M_LOG_WARN("automatic penalties: no pixel to sample, using λ1 = 8, λ2 = 16");
    p.p1 = 8, p.p2 = 16;
    return p;
  }
  const std::size_t k = std::min(c1.size() - 1, static_cast<std::size_t>(quantile * (c1.size() - 1)));
  std::nth_element(c1.begin(), c1.begin() + static_cast<std::ptrdiff_t>(k), c1.end());
  p.c1_quantile = c1[k];
  p.p1 = static_cast<int>(std::clamp<long>(std::lround(factor * p.c1_quantile), 1, kMaxPenalty));
  p.p2 = static_cast<int>(std::clamp<long>(std::lround(ratio * p.p1), p.p1, kMaxPenalty));
  return p;
}

LabelMap OptimiseDp(const CostVolume& volume, int p1, int p2, bool subpixel) {
  return OptimiseDp(FullVolumeCosts(volume), p1, p2, subpixel);
}

LabelMap OptimiseDp(const StoredCosts& volume, int p1, int p2, bool subpixel) {
  const std::vector<std::int16_t> labels = ScanlineDp(volume, p1, p2);
  LabelMap m = Empty(volume.width(), volume.height());
  const int stride = volume.stride();
  ParallelFor(0, volume.height(), [&](std::int64_t y0, std::int64_t y1) {
    auto reader = volume.Rows(static_cast<int>(y0), static_cast<int>(y1), true);
    for (int y = static_cast<int>(y0); y < y1; ++y) {
      const std::uint16_t* row = reader->Next();
      for (int x = 0; x < volume.width(); ++x) {
        const int j = labels[static_cast<std::size_t>(y) * volume.width() + x];
        if (j < 0) continue;
        const std::uint16_t* c = row + static_cast<std::size_t>(x) * stride;
        int b;
        double best, second;
        BestTwo(c, volume.labels(), &b, &best, &second);
        Finish(c[j], static_cast<std::size_t>(y) * m.width + x, j, c, volume.labels(), second, subpixel, m);
      }
    }
  });
  return m;
}

LabelMap OptimiseSgm(const CostVolume& volume, int paths, int p1, int p2, bool subpixel) {
  return OptimiseSgm(FullVolumeCosts(volume), paths, p1, p2, subpixel);
}

LabelMap OptimiseSgm(const CostSource& source, int paths, int p1, int p2, bool subpixel, bool subpixel_from_data) {
  SgmOptions options;
  options.paths = paths;
  options.p1 = p1;
  options.p2 = p2;
  options.Check();
  const int W = source.width(), D = source.labels(), stride = source.stride();
  LabelMap m = Empty(W, source.height());
  // Rows arrive once each, from either sweep's thread: disjoint writes. The
  // data costs come with the row, so a recomputing source is not read again.
  AggregateSgm(source, options, cv::Mat(), [&](int y, const std::uint16_t* sums, const std::uint16_t* data) {
    for (int x = 0; x < W; ++x) {
      const std::uint16_t* c = sums + static_cast<std::size_t>(x) * stride;
      const std::uint16_t* d = data + static_cast<std::size_t>(x) * stride;
      int b;
      double best, second;
      BestTwo(c, D, &b, &best, &second);
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      if (!Finish(d[b], i, b, c, D, second, subpixel, m)) continue;  // no view agrees at the chosen label
      if (subpixel_from_data && subpixel && b > 0 && b < D - 1 && d[b - 1] < kMaxCost && d[b + 1] < kMaxCost)
        m.fractional[i] = b + EquiangularOffset(d + (b - 1));
    }
  });
  return m;
}

}  // namespace v2m::dense
