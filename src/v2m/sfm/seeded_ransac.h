// OpenGV's RANSAC with a seed: SampleConsensusProblem draws its samples from
// rng_gen_, which it seeds from the clock (randomSeed = true) or with the
// constant 12345 (false), through std::uniform_int_distribution, whose output
// differs between standard libraries. SeedSampling replaces that generator by
// a SplitMix64 stream of our seed, so that the samples, and hence the model,
// are a function of the seed alone.
#pragma once

// OpenGV's sac headers use Eigen, pow/log and numeric_limits without
// including them.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include <opengv/sac/Ransac.hpp>

namespace v2m::sfm {

struct RansacOptions {
  double noise_angle_rad = 1e-3;  // σ_ang of one observation (PixelNoiseToAngle)
  double inlier_sigmas = 3;       // an observation is an inlier within this many σ_ang
  double probability = 0.999;     // of drawing one outlier-free sample
  int max_iterations = 2000;
  std::uint64_t seed = 1;
  // InvalidArgument naming the option when out of range.
  void Check() const;
  // The inlier angle: inlier_sigmas × noise_angle_rad.
  double InlierAngle() const { return inlier_sigmas * noise_angle_rad; }
};

template <class Problem>
void SeedSampling(Problem& problem, std::uint64_t seed) {
  auto state = std::make_shared<std::uint64_t>(seed);
  problem.rng_gen_ = std::make_shared<std::function<int()>>([state] {
    std::uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<int>(z >> 33);  // 31 bits: non-negative, as rnd() % n needs
  });
}

// Runs OpenGV's RANSAC on `problem` (seeded with options.seed) with OpenGV's
// distance threshold `threshold` (1 − cos of an angle for its problems).
// Returns false when no model was found.
template <class Problem>
bool RunRansac(const std::shared_ptr<Problem>& problem, double threshold, const RansacOptions& options,
               typename Problem::model_t& model, std::vector<int>& inliers) {
  SeedSampling(*problem, options.seed);
  opengv::sac::Ransac<Problem> ransac(options.max_iterations, threshold, options.probability);
  ransac.sac_model_ = problem;
  if (!ransac.computeModel(0)) return false;
  model = ransac.model_coefficients_;
  inliers = ransac.inliers_;
  return true;
}

// OpenGV's distance of an angular error α: 1 − cos α.
inline double CosineDistance(double angle_rad) { return 1.0 - std::cos(angle_rad); }

}  // namespace v2m::sfm
