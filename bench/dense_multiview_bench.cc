// Multi-view depth maps on a `video2mesh synth` dataset: accuracy against the
// exact ground truth, time per stage and memory, for a list of
// configurations (the ablation table of docs/dense_multiview.md).
//
//   v2m_bench_dense_multiview DATASET [FRAMES] [CONFIGS] [THREADS]
//     FRAMES   comma-separated frame indices (default 10,20,30,40,50)
//     CONFIGS  comma-separated method:cost:prior[:paths] (default sgm:sad:on)
//              e.g. local:sad:on,local:sad:off,dp:sad:on,sgm:sad:on,sgm:sad:off,sgm:census:on
//              (more tokens after the paths: see the parser below)
//
// Per configuration it prints one row: fraction of ground-truth pixels within
// 1 % relative depth (whole frame, textured = outside gt/weak, weak), N_B in
// ‰ (label error > 1 of 128 labels over the ground-truth range, of the valid
// pixels, as `video2mesh eval depth`), density, wall and CPU seconds per frame
// (sweep / total), pixel·label·view evaluations per second of the sweep (those
// actually evaluated), the peak memory of the formula, the share of the
// pixel-label pairs evaluated (< 100 % with a label window), CPU seconds of
// the sweep and evaluations per CPU second, and the process's peak RSS.
#include "v2m/core/parallel.h"
#include "v2m/dense/multiview_input.h"
#include "v2m/eval/depth_metrics.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using namespace v2m;

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_utime.tv_usec * 1e-6 + u.ru_stime.tv_sec + u.ru_stime.tv_usec * 1e-6;
}

// Peak resident memory of the process so far (includes the loaded sequence:
// run one configuration per process to read one configuration's peak).
double MaxRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

struct Totals {
  double truth = 0, within = 0, tex_truth = 0, tex_within = 0, weak_truth = 0, weak_within = 0;
  double valid = 0, bad = 0, weak_valid = 0, weak_bad = 0;
  double wall_sweep = 0, wall = 0, cpu = 0, cpu_sweep = 0, evaluations = 0, nominal = 0;
  std::size_t peak = 0;
  int frames = 0, labels = 0;
};

void Add(const eval::DepthStats& s, double* truth, double* within, double* valid = nullptr, double* bad = nullptr) {
  *truth += s.truth_pixels;
  for (const auto& w : s.within)
    if (std::abs(w.tolerance - 0.01) < 1e-9) *within += w.of_truth * s.truth_pixels;
  if (valid) *valid += s.valid_pixels, *bad += s.bad;
}

// Where the textured ground-truth pixels that miss 1 % fail (token `an`):
// no depth; 1–2 % (sub-label); > 2 % at a depth edge (a 3 × 3 neighbour
// differs by > 5 % in the ground truth); > 2 % seen by < 2 neighbours (the
// ground-truth point, transferred into neighbour k, disagrees with k's
// ground-truth depth by > 1 %: occluded or outside); > 2 % elsewhere.
struct Failures {
  double textured = 0, missing = 0, sub = 0, edge = 0, occluded = 0, other = 0;
};

void AnalyseFailures(const dense::LoadedSequence& seq, const fs::path& gt, int f, const dense::MultiViewResult& r,
                     const DepthMap& truth, const std::vector<std::uint8_t>& weak, Failures& out) {
  std::vector<DepthMap> nt;
  std::vector<Mat34d> np;
  for (int k : r.subsequence.neighbours) {
    nt.push_back(io::ReadDepthMap(gt / "depth" / (seq.stems[k] + ".depth.bin")));
    np.push_back(NormalizeCamera(seq.input.frames[k].P));
  }
  const ReferenceView ref(seq.input.frames[f].P);
  const int W = truth.width(), H = truth.height();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      const float t = truth.at(x, y), e = r.depth.at(x, y);
      if (!(t > 0) || (!weak.empty() && weak[i])) continue;
      ++out.textured;
      const double rel = e > 0 ? std::abs(e - t) / t : 1;
      if (rel <= 0.01) continue;
      if (!(e > 0)) { ++out.missing; continue; }
      if (rel <= 0.02) { ++out.sub; continue; }
      bool edge = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int u = std::clamp(x + dx, 0, W - 1), v = std::clamp(y + dy, 0, H - 1);
          const float n = truth.at(u, v);
          edge |= !(n > 0) || std::abs(n - t) > 0.05 * t;
        }
      if (edge) { ++out.edge; continue; }
      const Vec3d X = ref.BackProject(Vec2d(x, y), t);
      int seen = 0;
      for (std::size_t k = 0; k < nt.size(); ++k) {
        const Vec3d q = np[k] * X.homogeneous();
        if (!(q.z() > 0)) continue;
        const int u = static_cast<int>(std::lround(q.x() / q.z())), v = static_cast<int>(std::lround(q.y() / q.z()));
        if (u < 0 || v < 0 || u >= nt[k].width() || v >= nt[k].height()) continue;
        const float dk = nt[k].at(u, v);
        seen += dk > 0 && std::abs(dk - q.z()) <= 0.01 * q.z();
      }
      if (seen < 2) ++out.occluded;
      else ++out.other;
    }
}

// Sub-label error of the textured pixels that have a depth (token `hist`), in
// units of the run's labels: est − true label in ¼-label bins over ±3, the
// fractional part of the estimated label (pixel locking: a uniform histogram
// when the sub-pixel step is unbiased) and of the true label, and the mean
// relative depth step of one label.
struct LabelHistogram {
  std::vector<double> error = std::vector<double>(26, 0), frac = std::vector<double>(8, 0),
                      true_frac = std::vector<double>(8, 0);
  double count = 0, step = 0;
};

void AddLabelHistogram(const dense::MultiViewResult& r, const DepthMap& truth, const std::vector<std::uint8_t>& weak,
                       LabelHistogram& h) {
  const InverseDepthLabels labels(r.range.d_min, r.range.d_max, r.S);
  for (std::size_t i = 0; i < truth.depth().size(); ++i) {
    const float t = truth.depth()[i], e = r.depth.depth()[i];
    if (!(t > 0) || !(e > 0) || (!weak.empty() && weak[i])) continue;
    const double le = labels.Label(e), lt = labels.Label(t), err = le - lt;
    const int bin = err < -3 ? 0 : err >= 3 ? 25 : 1 + static_cast<int>(std::floor((err + 3) * 4));
    h.error[bin] += 1;
    h.frac[std::clamp(static_cast<int>((le - std::floor(le)) * 8), 0, 7)] += 1;
    h.true_frac[std::clamp(static_cast<int>((lt - std::floor(lt)) * 8), 0, 7)] += 1;
    h.step += std::abs(labels.Depth(lt + 0.5) - labels.Depth(lt - 0.5)) / t;
    h.count += 1;
  }
}

// Error classes of one frame as a colour image (token `imgDIR`): grey = within
// 1 % (weak roofs darker), red = too near by > 1 %, blue = too far, yellow
// = no depth, black = no ground truth.
void WriteErrorImage(const fs::path& path, const dense::MultiViewResult& r, const DepthMap& truth,
                     const std::vector<std::uint8_t>& weak) {
  cv::Mat img(truth.height(), truth.width(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < truth.height(); ++y)
    for (int x = 0; x < truth.width(); ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * truth.width() + x;
      const float t = truth.at(x, y), e = r.depth.at(x, y);
      if (!(t > 0)) continue;
      cv::Vec3b& c = img.at<cv::Vec3b>(y, x);
      const bool w = !weak.empty() && weak[i];
      if (!(e > 0)) c = {0, 220, 220};
      else if (e < 0.99f * t) c = {40, 40, 230};
      else if (e > 1.01f * t) c = {230, 80, 40};
      else c = w ? cv::Vec3b(90, 90, 90) : cv::Vec3b(170, 170, 170);
    }
  io::WriteImage(path, img);
}

// How well the confidence ranks the depths (token `conf`): share within 1 %
// of the 50 % / 80 % / 100 % most confident ground-truth pixels with a depth.
void AddConfidence(const dense::MultiViewResult& r, const DepthMap& truth, std::vector<std::pair<float, bool>>& out) {
  for (std::size_t i = 0; i < truth.depth().size(); ++i) {
    const float t = truth.depth()[i], e = r.depth.depth()[i];
    if (t > 0 && e > 0) out.emplace_back(r.depth.confidence()[i], std::abs(e - t) <= 0.01f * t);
  }
}

void PrintConfidence(std::vector<std::pair<float, bool>> v) {
  if (v.empty()) return;
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::printf("  within 1 %% of the most confident pixels with a depth:");
  for (double share : {0.5, 0.8, 1.0}) {
    const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(share * v.size()));
    std::size_t ok = 0;
    for (std::size_t i = 0; i < n; ++i) ok += v[i].second;
    std::printf(" top %.0f%% %.2f%%", 100 * share, 100.0 * ok / n);
  }
  std::printf("\n");
}

void PrintLabelHistogram(const LabelHistogram& h) {
  if (h.count == 0) return;
  std::printf("  label error (est - true, textured, %%; bins of 1/4 label, <-3 … >=3):");
  for (double v : h.error) std::printf(" %.2f", 100 * v / h.count);
  std::printf("\n  fractional part of the estimated label (8 bins, %%):");
  for (double v : h.frac) std::printf(" %.1f", 100 * v / h.count);
  std::printf("\n  fractional part of the true label (8 bins, %%):");
  for (double v : h.true_frac) std::printf(" %.1f", 100 * v / h.count);
  std::printf("\n  mean relative depth step of one label: %.3f %%\n", 100 * h.step / h.count);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DATASET [FRAMES] [CONFIGS] [THREADS (default 2)]\n", argv[0]);
    return 2;
  }
  const fs::path gt = argv[1];
  const std::string frames_text = argc > 2 ? argv[2] : "10,20,30,40,50";
  const std::string configs = argc > 3 ? argv[3] : "sgm:sad:on";
  SetThreadCount(argc > 4 ? std::stoi(argv[4]) : 2);
  const dense::LoadedSequence seq = dense::LoadSequence(gt / "images", "colmap:" + (gt / "sparse").string());
  const std::vector<int> frames = dense::ParseFrameList(frames_text, seq.stems);
  std::printf("%-22s %8s %8s %8s %8s %9s %8s %7s %9s %9s %8s %9s %7s %6s %9s %11s %7s\n", "config", "all1%", "tex1%", "weak1%",
              "N_B‰", "N_Bweak‰", "density", "labels", "sweep_s", "total_s", "cpu_s", "Geval/s", "MiB", "eval%", "cpu_sweep", "Geval/cpu_s", "maxRSS");
  for (const std::string& config : Split(configs, ',')) {
    const auto parts = Split(config, ':');
    dense::MultiViewOptions o;
    bool analyse = false, histogram = false, confidence = false;
    std::vector<std::pair<float, bool>> ranked;
    std::string image_dir;
    o.method = dense::ParseMultiViewMethod(parts.at(0));
    o.sweep.cost = dense::ParseSweepCost(parts.at(1));
    o.prior = parts.at(2) == "on";
    if (parts.size() > 3) o.paths = std::stoi(parts[3]);
    // Further tokens: inv (prior interpolates 1/d), lin (interpolates d),
    // gN (γ = N), aN (A = N), oN (label oversampling N), cc (colour correction),
    // med (median fusion of the pairwise maps, Sec. 4.5.2), mpN (its minimum
    // of agreeing pairs), meN (its relative tolerance ε), lwN (label window
    // N around the prior), lsN (its largest band share), full (a full volume
    // even with a label window), an (where the textured pixels fail), hist (sub-label error histograms),
    // conf (accuracy of the most confident pixels), pc (median mode: C_0 (4.19) as the pairwise confidence),
    // csN (σ of C_0), mcN (median mode: most confident depth for K ≤ N), nomed (no 3 × 3 median), nofill (no border fill), imgDIR (error images into DIR),
    // K0N (K0 of (4.20) for every K), svN (K0 = 0 from N neighbours on), fvN (λ factor N for ≤ 3
    // neighbours; 0 = off), snap (consistent triangles take d_T), lrN / lqN (λ2/λ1 ratio, C1 quantile of λ1),
    // subagg (SGM sub-pixel from the aggregated sums, the former default),
    // rc (costs recomputed band by band instead of stored: the low-memory mode).
    for (std::size_t i = 4; i < parts.size(); ++i) {
      const std::string& p = parts[i];
      if (p == "med") o.mode = dense::MultiViewMode::kPairwiseMedian;
      else if (p.rfind("lw", 0) == 0) o.label_window = std::stoi(p.substr(2));
      else if (p == "full") o.store_ranges_only = false;
      else if (p == "rc") o.cost_storage = dense::CostStorage::kRecomputed;
      else if (p == "an") analyse = true;
      else if (p == "hist") histogram = true;
      else if (p == "conf") confidence = true;
      else if (p == "pc") o.fusion.peak_confidence = true;
      else if (p.rfind("mc", 0) == 0) o.fusion.most_confident_up_to = std::stoi(p.substr(2));
      else if (p.rfind("cs", 0) == 0) o.fusion.confidence_sigma = std::stod(p.substr(2));
      else if (p == "nomed") o.median = false;
      else if (p == "nofill") o.fill_border = false;
      else if (p == "snap") o.prior_options.snap = true;
      else if (p.rfind("lr", 0) == 0) o.lambda_ratio = std::stod(p.substr(2));
      else if (p.rfind("lq", 0) == 0) o.lambda_quantile = std::stod(p.substr(2));
      else if (p.rfind("img", 0) == 0) image_dir = p.substr(3);
      else if (p.rfind("K0", 0) == 0) o.sweep.aggregation.k0 = std::stoi(p.substr(2)), o.single_view_neighbours = 0;
      else if (p.rfind("sv", 0) == 0) o.single_view_neighbours = std::stoi(p.substr(2));
      else if (p == "subagg") o.subpixel_from_data = false;
      else if (p.rfind("ls", 0) == 0) o.label_window_max_share = std::stod(p.substr(2));
      else if (p.rfind("mp", 0) == 0) o.fusion.min_inliers = std::stoi(p.substr(2));
      else if (p.rfind("me", 0) == 0) o.fusion.epsilon = std::stod(p.substr(2));
      else if (p == "inv") o.prior_options.inverse_depth = true;
      else if (p == "lin") o.prior_options.inverse_depth = false;
      else if (p == "cc") o.prior_options.colour_correction = true;
      else if (p[0] == 'g') o.prior_options.gamma = std::stod(p.substr(1));
      else if (p[0] == 'a') o.prior_options.amplitude = std::stod(p.substr(1));
      else if (p[0] == 'o') o.label_oversampling = std::stod(p.substr(1));
      else if (p[0] == 't') o.sweep.sad_truncation = std::stod(p.substr(1));
      else if (p.rfind("fv", 0) == 0) o.few_views_lambda_factor = std::stod(p.substr(2));
      else if (p[0] == 'f') o.lambda_factor = std::stod(p.substr(1));
      else if (p[0] == 'w') o.sweep.window = std::stoi(p.substr(1));
      else if (p[0] == 'l') o.labels = std::stoi(p.substr(1));
      else if (p[0] == 'k') o.sweep.aggregation.accept = std::stod(p.substr(1));
      else if (p[0] == 'b') o.sweep.aggregation.b = std::stod(p.substr(1));
    }
    Totals t;
    Failures fail;
    LabelHistogram hist;
    for (int f : frames) {
      const double cpu0 = CpuSeconds();
      const dense::MultiViewResult r = dense::ComputeDepthMap(seq.input, f, o);
      t.cpu += CpuSeconds() - cpu0;
      t.wall += r.seconds_total, t.wall_sweep += r.seconds_sweep, t.cpu_sweep += r.cpu_seconds_sweep;
      const double pairs = static_cast<double>(r.depth.width()) * r.depth.height() * (r.S + 1) * r.subsequence.neighbours.size();
      t.nominal += pairs;
      t.evaluations += pairs * r.evaluated_share;
      t.peak = std::max(t.peak, r.peak_bytes);
      t.labels = r.S + 1;
      ++t.frames;
      const DepthMap truth = io::ReadDepthMap(gt / "depth" / (seq.stems[f] + ".depth.bin"));
      eval::DepthEvalOptions eo;
      float lo = 0, hi = 0;
      for (float d : truth.depth())
        if (d > 0) lo = lo > 0 ? std::min(lo, d) : d, hi = std::max(hi, d);
      eo.labels = InverseDepthLabels(lo, hi, 128);
      std::vector<eval::DepthRegion> regions;
      const fs::path weak_path = gt / "gt" / "weak" / (seq.stems[f] + ".png");
      if (fs::exists(weak_path)) {
        const cv::Mat mask = io::ReadImage(weak_path, cv::IMREAD_GRAYSCALE);
        eval::DepthRegion weak{"weak", std::vector<std::uint8_t>(mask.total())}, tex{"textured", {}};
        for (std::size_t i = 0; i < mask.total(); ++i) weak.mask[i] = mask.data[i] != 0;
        tex.mask.resize(weak.mask.size());
        for (std::size_t i = 0; i < tex.mask.size(); ++i) tex.mask[i] = !weak.mask[i];
        regions = {weak, tex};
      }
      if (analyse) AnalyseFailures(seq, gt, f, r, truth, regions.empty() ? std::vector<std::uint8_t>{} : regions[0].mask, fail);
      if (!image_dir.empty())
        WriteErrorImage(fs::path(image_dir) / (seq.stems[f] + ".err.png"), r, truth,
                        regions.empty() ? std::vector<std::uint8_t>{} : regions[0].mask);
      if (confidence) AddConfidence(r, truth, ranked);
      if (histogram) AddLabelHistogram(r, truth, regions.empty() ? std::vector<std::uint8_t>{} : regions[0].mask, hist);
      const eval::DepthEvaluation e = eval::EvaluateDepth(r.depth, truth, eo, regions);
      Add(e.all, &t.truth, &t.within, &t.valid, &t.bad);
      for (const auto& [name, s] : e.regions) {
        if (name == "weak") Add(s, &t.weak_truth, &t.weak_within, &t.weak_valid, &t.weak_bad);
        else Add(s, &t.tex_truth, &t.tex_within);
      }
    }
    auto pct = [](double a, double b) { return b > 0 ? 100 * a / b : 0.0; };
    std::printf("%-22s %7.2f%% %7.2f%% %7.2f%% %8.2f %9.2f %7.2f%% %7d %9.3f %9.3f %8.3f %9.3f %7.1f %5.1f%% %9.3f %11.3f %7.1f\n", config.c_str(),
                pct(t.within, t.truth), pct(t.tex_within, t.tex_truth), pct(t.weak_within, t.weak_truth),
                10 * pct(t.bad, t.valid), 10 * pct(t.weak_bad, t.weak_valid), pct(t.valid, t.truth), t.labels,
                t.wall_sweep / t.frames, t.wall / t.frames, t.cpu / t.frames, t.evaluations / t.wall_sweep / 1e9,
                t.peak / 1048576.0, pct(t.evaluations, t.nominal), t.cpu_sweep / t.frames,
                t.evaluations / t.cpu_sweep / 1e9, MaxRssMiB());
    if (analyse && fail.textured > 0)
      std::printf("  textured pixels missing 1 %%: no depth %.2f%%, 1-2 %% %.2f%%, >2 %% at depth edges %.2f%%, "
                  ">2 %% seen by < 2 neighbours %.2f%%, >2 %% elsewhere %.2f%% (of the textured pixels)\n",
                  100 * fail.missing / fail.textured, 100 * fail.sub / fail.textured, 100 * fail.edge / fail.textured,
                  100 * fail.occluded / fail.textured, 100 * fail.other / fail.textured);
    if (histogram) PrintLabelHistogram(hist);
    if (confidence) PrintConfidence(std::move(ranked));
    std::fflush(stdout);
  }
  return 0;
}
