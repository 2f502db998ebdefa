// Bundle adjustment and hierarchical SfM on synthetic flights of growing
// length (src/v2m/sfm/ba_test_scene.h: 640×480, f = 500, 0.5 px noise):
// time, iterations, peak memory and accuracy after 7-DoF alignment, to show
// how the cost grows with the number of frames and which Schur solver wins.
//
//   v2m_bench_sfm_ba [--frames 100,300,1000] [--threads N] [--no-iterative] [--verbose] [--json]
//
// --verbose prints the hierarchical SfM's summary (every merge and final BA).
//
// Per length: (1) one BA of all frames from perturbed poses and points with
// the budget n0 = 500 (steps 2–3's BA), SPARSE_SCHUR and ITERATIVE_SCHUR;
// (2) the hierarchical SfM from 6-frame sub-reconstructions overlapping by 2,
// each in its own random similarity, focal 3 % off (steps 2–4).
#include "v2m/sfm/ba_test_scene.h"
#include "v2m/sfm/bundle_adjustment.h"
#include "v2m/sfm/hierarchical_sfm.h"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

using namespace v2m;
using namespace v2m::sfm;

namespace {

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

void Print(bool json, const std::string& what, int frames, int points, long observations, double time_s,
           double cpu_s, int iterations, double rms, const testing::TruthComparison& c) {
  if (json) {
    std::printf(
        "{\"bench\":\"sfm_ba\",\"case\":\"%s\",\"frames\":%d,\"points\":%d,\"observations\":%ld,\"time_s\":%.3f,"
        "\"cpu_s\":%.3f,"
        "\"iterations\":%d,\"rms_px\":%.4f,\"rotation_median_deg\":%.5f,\"centre_median_percent\":%.5f,"
        "\"focal_error_percent\":%.4f,\"peak_rss_mb\":%.0f}\n",
        what.c_str(), frames, points, observations, time_s, cpu_s, iterations, rms, c.median_rotation_deg,
        100 * c.median_centre_fraction, 100 * (c.focal_ratio - 1), PeakRssMb());
  } else {
    std::printf("%-26s %6d %8d %9ld %9.2f %9.2f %6d %8.4f %10.5f %10.5f %9.4f %8.0f\n", what.c_str(), frames,
                points, observations, time_s, cpu_s, iterations, rms, c.median_rotation_deg, 100 * c.median_centre_fraction,
                100 * (c.focal_ratio - 1), PeakRssMb());
  }
  std::fflush(stdout);
}

std::vector<Reconstruction> Parts(const testing::BaTestScene& scene, int size, int overlap) {
  const int frames = static_cast<int>(scene.truth.poses.size());
  std::vector<Reconstruction> parts;
  synth::Rng rng(17);
  for (int first = 0; first + overlap < frames; first += size - overlap) {
    Reconstruction part = testing::SubReconstruction(scene.truth, first, std::min(frames - 1, first + size - 1));
    part.intrinsics.fx = part.intrinsics.fy = 1.03 * scene.truth.intrinsics.fx;
    const testing::TestSimilarity sim = testing::RandomSimilarity(rng);
    testing::ApplyTestSimilarity(sim, part);
    testing::Perturb(part, 0.2, 0.01 * sim.s, 0.03 * sim.s, 100 + first);
    parts.push_back(std::move(part));
  }
  return parts;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> lengths = {100, 300, 1000};
  int threads = 1;
  bool json = false, iterative = true, verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--verbose") {
      verbose = true;
    } else if (a == "--no-iterative") {
      iterative = false;
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::stoi(argv[++i]);
    } else if (a == "--frames" && i + 1 < argc) {
      lengths.clear();
      std::stringstream list(argv[++i]);
      for (std::string n; std::getline(list, n, ',');) lengths.push_back(std::stoi(n));
    } else {
      std::fprintf(stderr, "usage: %s [--frames 100,300,1000] [--threads N] [--no-iterative] [--verbose] [--json]\n",
                   argv[0]);
      return 2;
    }
  }
  if (!json)
    std::printf("%-26s %6s %8s %9s %9s %9s %6s %8s %10s %10s %9s %8s\n", "case", "frames", "points", "obs",
                "time_s", "cpu_s", "iters", "rms_px", "rot_med°", "centre_%", "focal_%", "rss_MB");
  for (int n : lengths) {
    testing::BaTestSceneOptions so;
    so.frames = n;
    const testing::BaTestScene scene = testing::MakeBaTestScene(so);
    for (BaLinearSolver solver : {BaLinearSolver::kSparseSchur, BaLinearSolver::kIterativeSchur}) {
      if (solver == BaLinearSolver::kIterativeSchur && !iterative) continue;
      Reconstruction rec = scene.truth;
      testing::Perturb(rec, 0.3, 0.1, 0.1, 1);
      BundleAdjustmentOptions o;
      o.feature_budget = 500;
      o.linear_solver = solver;
      o.num_threads = threads;
      o.filter_rounds = 1;
      const double cpu0 = CpuSeconds();
      const BundleAdjustmentSummary s = BundleAdjust(rec, o);
      const double cpu = CpuSeconds() - cpu0;
      Print(json, solver == BaLinearSolver::kSparseSchur ? "ba_budget_sparse_schur" : "ba_budget_iterative_schur",
            n, s.points_in_budget, s.observations, s.time_s, cpu, s.iterations, s.final_rms_px,
            testing::CompareToTruth(rec, scene.truth, scene.trajectory_length));
    }
    HierarchicalSfmOptions ho;
    ho.ba.num_threads = threads;
    HierarchicalSfmSummary hs;
    std::vector<Reconstruction> parts = Parts(scene, 6, 2);
    const double cpu0 = CpuSeconds();
    const Reconstruction rec = HierarchicalSfm(std::move(parts), ho, &hs);
    const double cpu = CpuSeconds() - cpu0;
    int iterations = hs.refine_with_budget.iterations + hs.refine_all.iterations;
    for (const MergeRecord& m : hs.merges) iterations += m.merge.ba.iterations;
    Print(json, "hierarchical_sfm", n, static_cast<int>(rec.points.size()), hs.refine_all.observations, hs.time_s,
          cpu, iterations, hs.refine_all.final_rms_px, testing::CompareToTruth(rec, scene.truth, scene.trajectory_length));
    if (verbose) std::printf("%s\n", hs.ToString().c_str());
    if (!json) {
      double merge_time = 0;
      for (const MergeRecord& m : hs.merges) merge_time += m.merge.ba.time_s;
      std::printf("    merges %.2f s (%zu), step 3 %.2f s, step 4 %.2f s; %s\n", merge_time, hs.merges.size(),
                  hs.refine_with_budget.time_s, hs.refine_all.time_s, hs.calibration.note.c_str());
    }
  }
  return 0;
}
