#include "v2m/dense/median_fusion.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <memory>

namespace v2m::dense {

void MedianFusionOptions::Check() const {
  if (!(epsilon > 0 && epsilon < 1)) throw InvalidArgument("median fusion: epsilon must be in (0, 1)");
  if (iterations < 0 || iterations > 100) throw InvalidArgument("median fusion: iterations must be in 0 … 100");
  if (!(beta >= 0 && beta <= 10)) throw InvalidArgument("median fusion: beta must be in [0, 10]");
  if (min_inliers < 0) throw InvalidArgument("median fusion: min_inliers must be ≥ 0 (0 = max(2, ⌈K/3⌉))");
  if (!(prior_weight >= 0 && std::isfinite(prior_weight)))
    throw InvalidArgument("median fusion: prior_weight must be ≥ 0");
  if (most_confident_up_to < 0) throw InvalidArgument("median fusion: most_confident_up_to must be ≥ 0 (0 = off)");
  if (!(confidence_sigma > 0 && std::isfinite(confidence_sigma)))
    throw InvalidArgument("median fusion: confidence_sigma must be > 0");
}

int MedianFusionOptions::MinInliers(int K) const {
  const int m = min_inliers > 0 ? min_inliers : std::max(2, (K + 2) / 3);
  return std::max(1, std::min(m, K));
}

namespace {

// One pixel: obs[0 … K−1] pairwise (0 = none), obs[K] = d_T (0 = none).
// Returns the fused depth (0 = undefined) and the inlier flags in `inlier`.
double FusePixel(const double* obs, int K, const MedianFusionOptions& o, int min_inliers, double* weight,
                 bool* inlier, double* scratch) {
  const int n = K + 1;
  double wsum = 0;
  for (int k = 0; k < n; ++k) {
    weight[k] = obs[k] > 0 ? (k == K ? o.prior_weight : 1.0) : 0.0;
    wsum += weight[k];
  }
  if (!(wsum > 0)) return 0;
  auto mean = [&] {
    double s = 0, w = 0;
    for (int k = 0; k < n; ++k) s += weight[k] * obs[k], w += weight[k];
    return s / w;
  };
  double d = mean();
  for (int it = 0; it < o.iterations; ++it) {
    double wmax = 0;
    for (int k = 0; k < n; ++k) {
      if (weight[k] == 0) continue;
      weight[k] *= std::pow(std::max(std::abs(obs[k] - d), 1e-4 * d), -o.beta);
      wmax = std::max(wmax, weight[k]);
    }
    for (int k = 0; k < n; ++k) weight[k] /= wmax;  // renormalise (no underflow)
    d = mean();
  }
  int m = 0, pairwise = 0;
  for (int k = 0; k < n; ++k) {
    inlier[k] = obs[k] > 0 && (k < K || o.prior_weight > 0) && std::abs(obs[k] - d) < o.epsilon * d;
    if (inlier[k]) scratch[m++] = obs[k], pairwise += k < K;
  }
  if (pairwise < min_inliers) return 0;
  std::sort(scratch, scratch + m);
  return m % 2 ? scratch[m / 2] : 0.5 * (scratch[m / 2 - 1] + scratch[m / 2]);
}

// The valid observation of the highest confidence (ties: the first), or −1.
int MostConfident(const double* obs, const std::vector<std::vector<float>>& confidences, std::size_t i) {
  int best = -1;
  for (int k = 0; k < static_cast<int>(confidences.size()); ++k)
    if (obs[k] > 0 && (best < 0 || confidences[k][i] > confidences[best][i])) best = k;
  return best;
}

}  // namespace

FusedDepth FuseMedian(const std::vector<std::vector<float>>& depths, const std::vector<std::vector<float>>& confidences,
                      const std::vector<float>& prior, const MedianFusionOptions& options) {
  options.Check();
  if (depths.empty()) throw InvalidArgument("median fusion: no pairwise depth map");
  const std::size_t N = depths[0].size();
  const int K = static_cast<int>(depths.size());
  if (confidences.size() != depths.size()) throw InvalidArgument("median fusion: one confidence map per depth map");
  for (int k = 0; k < K; ++k)
    if (depths[k].size() != N || confidences[k].size() != N)
      throw InvalidArgument("median fusion: the pairwise maps differ in size");
  if (!prior.empty() && prior.size() != N) throw InvalidArgument("median fusion: the prior differs in size");
  const int min_inliers = options.MinInliers(K);
  FusedDepth out;
  out.depth.assign(N, 0.f);
  out.confidence.assign(N, 0.f);
  out.inliers.assign(N, 0);
  constexpr std::int64_t kChunk = 4096;
  const std::int64_t chunks = (static_cast<std::int64_t>(N) + kChunk - 1) / kChunk;
  ParallelFor(0, chunks, [&](std::int64_t c0, std::int64_t c1) {
    std::vector<double> obs(K + 1), weight(K + 1), scratch(K + 1);
    const std::unique_ptr<bool[]> inlier(new bool[static_cast<std::size_t>(K) + 1]);
    for (std::size_t i = static_cast<std::size_t>(c0 * kChunk); i < std::min(N, static_cast<std::size_t>(c1 * kChunk));
         ++i) {
      for (int k = 0; k < K; ++k) obs[k] = depths[k][i] > 0 ? depths[k][i] : 0.0;
      obs[K] = !prior.empty() && prior[i] > 0 ? prior[i] : 0.0;
      if (K <= options.most_confident_up_to) {
        const int b = MostConfident(obs.data(), confidences, i);
        if (b < 0) continue;
        int agree = 0;
        for (int k = 0; k < K; ++k) agree += obs[k] > 0 && std::abs(obs[k] - obs[b]) < options.epsilon * obs[b];
        out.depth[i] = static_cast<float>(obs[b]);
        out.confidence[i] = static_cast<float>(std::clamp(static_cast<double>(confidences[b][i]) * agree / K, 0.0, 1.0));
        out.inliers[i] = static_cast<std::uint8_t>(agree);
        continue;
      }
      const double d = FusePixel(obs.data(), K, options, min_inliers, weight.data(), inlier.get(), scratch.data());
      if (!(d > 0)) continue;
      double conf = 0;
      int m = 0;
      for (int k = 0; k < K; ++k)
        if (inlier[k]) conf += confidences[k][i], ++m;
      out.depth[i] = static_cast<float>(d);
      out.confidence[i] = static_cast<float>(std::clamp(conf / K, 0.0, 1.0));
      out.inliers[i] = static_cast<std::uint8_t>(std::min(m, 255));
    }
  });
  return out;
}

}  // namespace v2m::dense
