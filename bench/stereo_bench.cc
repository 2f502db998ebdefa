// Binocular SGM against OpenCV 4.6 StereoSGBM, same images, same run.
//
//   build/bench/v2m_bench_stereo                  # Cones + Aloe, 5 timed runs each
//   build/bench/v2m_bench_stereo --repeat 9 --pairs cones --json out.jsonl
//
// For every pair and method: median wall time of the timed runs (after one
// warm-up; the runs of the methods are interleaved, round by round), throughput W·H·D / time in million disparity evaluations per
// second (MDE/s), the ratio to OpenCV's MODE_HH and MODE_SGBM_3WAY, quality
// against the ground truth (eval::EvaluateDisparity: bad > 1 px over all
// pixels with ground truth, missing output counted as bad; over the valid
// pixels only; density) and the peak memory of one run, measured in a child
// process (this program re-executed with --child-memory) as VmHWM − VmRSS
// before the call, against 2·W·H·D bytes (one uint16 volume).
//
// OpenCV: StereoSGBM::create(0, D rounded up to 16, blockSize 5, P1 = 8·25,
// P2 = 32·25, disp12MaxDiff 0, preFilterCap 0, uniquenessRatio 5), grey
// input, cv::setNumThreads(threads). Ours: dense::MatchRectified with the
// defaults of `video2mesh stereo` (census 7×5 for SGM, 9×7 for DP and local, + 3×3, automatic λ, sub-pixel,
// median, LR check, no confidence map) and 8 or 16 paths,
// v2m::SetThreadCount(threads); ours-sgm8-ws reuses one SgmWorkspace over its
// runs (no fresh volume per call). --verbose adds λ, the split into the left
// strip x < D and the rest, and a histogram of the signed error.
#include "v2m/core/parallel.h"
#include "v2m/dense/simd.h"
#include "v2m/dense/stereo.h"
#include "v2m/eval/disparity_metrics.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Pair {
  std::string name;
  cv::Mat left, right, truth;
  double truth_scale = 1;
  int labels = 64;
};

fs::path SharedData() {
  if (const char* env = std::getenv("V2M_SHARED_DATA")) return env;
  return fs::path(V2M_SOURCE_DIR) / ".." / "shared" / "data";
}

bool LoadPair(const std::string& name, Pair* p) {
  fs::path l, r, t;
  p->name = name;
  if (name == "cones") {
    const fs::path d = SharedData() / "middlebury-stereo" / "cones";
    l = d / "im2.png", r = d / "im6.png", t = d / "disp2.png";
    p->truth_scale = 4, p->labels = 64;
  } else if (name == "aloe") {
    const fs::path d = "/usr/share/doc/opencv-doc/examples/data";
    l = d / "aloeL.jpg", r = d / "aloeR.jpg", t = d / "aloeGT.png";
    p->truth_scale = 1, p->labels = 224;
  } else {
    std::fprintf(stderr, "unknown pair %s (cones, aloe)\n", name.c_str());
    return false;
  }
  p->left = cv::imread(l.string(), cv::IMREAD_GRAYSCALE);
  p->right = cv::imread(r.string(), cv::IMREAD_GRAYSCALE);
  p->truth = cv::imread(t.string(), cv::IMREAD_UNCHANGED);
  if (p->left.empty() || p->right.empty() || p->truth.empty()) {
    std::fprintf(stderr, "skipping %s: cannot read %s / %s / %s\n", name.c_str(), l.c_str(), r.c_str(), t.c_str());
    return false;
  }
  if (p->truth.channels() > 1) cv::extractChannel(p->truth, p->truth, 0);
  double lo, hi;
  cv::minMaxLoc(p->truth, &lo, &hi);
  // Enough labels for the ground truth, a multiple of 16 (OpenCV needs it).
  p->labels = std::max(p->labels, (static_cast<int>(hi / p->truth_scale) + 1 + 15) / 16 * 16);
  return true;
}

struct Method {
  std::string name;
  // Returns the disparity as CV_32F with NaN = no value.
  std::function<cv::Mat(const Pair&)> run;
};

// Our base options: the CLI defaults, changed by --set key=value.
v2m::dense::StereoOptions g_base = [] {
  v2m::dense::StereoOptions o;
  o.confidence = false;  // as `video2mesh stereo` without --confidence
  return o;
}();
std::vector<std::string> g_sets;
std::string g_save;
bool g_verbose = false;
int g_p1 = 0, g_p2 = 0, g_maxcost = 0;
double g_c1 = 0, g_c2 = 0;  // folder for disparity pictures

cv::Mat RunOpenCv(const Pair& p, int mode) {
  const int D = (p.labels + 15) / 16 * 16;
  auto sgbm = cv::StereoSGBM::create(0, D, 5, 8 * 25, 32 * 25, 0, 0, 5, 0, 0, mode);
  cv::Mat raw;
  sgbm->compute(p.left, p.right, raw);  // CV_16S, ×16, negative = no value
  cv::Mat out(raw.size(), CV_32F);
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const short v = raw.at<short>(y, x);
      out.at<float>(y, x) = v < 0 ? std::numeric_limits<float>::quiet_NaN() : v / 16.f;
    }
  return out;
}

cv::Mat RunOurs(const Pair& p, v2m::dense::StereoOptions o, v2m::dense::SgmWorkspace* workspace = nullptr) {
  o.max_disparity = p.labels;
  const v2m::dense::StereoResult r = v2m::dense::MatchRectified(p.left, p.right, o, workspace);
  g_p1 = r.p1, g_p2 = r.p2, g_maxcost = r.max_cost, g_c1 = r.auto_penalties.c1_quantile, g_c2 = r.auto_penalties.c2_quantile;
  return v2m::eval::DisparityToFloat(r.disparity, 1, true);
}

void SetOption(const std::string& kv) {
  const std::size_t eq = kv.find('=');
  if (eq == std::string::npos) throw std::runtime_error("--set " + kv + ": expected key=value");
  const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
  auto& o = g_base;
  const int i = std::atoi(v.c_str());
  if (k == "cost") o.cost.type = v2m::dense::ParseCostType(v);
  else if (k == "window") o.cost.window = i;
  else if (k == "census") std::sscanf(v.c_str(), "%dx%d", &o.cost.census_width, &o.cost.census_height);
  else if (k == "trunc") o.cost.truncation = i;
  else if (k == "maxcost") o.cost.max_cost = i;
  else if (k == "p1") o.p1 = i;
  else if (k == "p2") o.p2 = i;
  else if (k == "p2g") o.p2_gradient = i;
  else if (k == "factor") o.auto_penalty.factor = std::atof(v.c_str());
  else if (k == "ratio") o.auto_penalty.ratio = std::atof(v.c_str());
  else if (k == "quantile") o.auto_penalty.quantile = std::atof(v.c_str());
  else if (k == "stat") o.auto_penalty.statistic = v == "c2" ? v2m::dense::AutoPenaltyOptions::Statistic::kC2
                                                              : v2m::dense::AutoPenaltyOptions::Statistic::kC1;
  else if (k == "uniqueness") o.uniqueness = i;
  else if (k == "sample_rows") o.auto_penalty.sample_rows = i;
  else if (k == "sample_period") o.auto_penalty.sample_period = i;
  else if (k == "fill") o.fill = i != 0;
  else if (k == "median") o.median = i != 0;
  else if (k == "subpixel") o.subpixel = i != 0;
  else if (k == "lr") o.lr_check = i != 0;
  else if (k == "lrdiff") o.lr_max_diff = i;
  else if (k == "oof") o.keep_out_of_frame = i != 0;
  else throw std::runtime_error("--set: unknown key " + k);
}

std::vector<Method> Methods() {
  using v2m::dense::StereoMethod;
  std::vector<Method> m;
  m.push_back({"opencv-hh", [](const Pair& p) { return RunOpenCv(p, cv::StereoSGBM::MODE_HH); }});
  m.push_back({"opencv-3way", [](const Pair& p) { return RunOpenCv(p, cv::StereoSGBM::MODE_SGBM_3WAY); }});
  m.push_back({"opencv-sgbm", [](const Pair& p) { return RunOpenCv(p, cv::StereoSGBM::MODE_SGBM); }});
  for (int paths : {8, 16}) {
    v2m::dense::StereoOptions o = g_base;
    o.paths = paths;
    m.push_back({"ours-sgm" + std::to_string(paths), [o](const Pair& p) { return RunOurs(p, o); }});
  }
  {
    v2m::dense::StereoOptions o = g_base;
    o.fill = true;
    m.push_back({"ours-sgm8-fill", [o](const Pair& p) { return RunOurs(p, o); }});
  }
  {
    // The same as ours-sgm8, but every run reuses one SgmWorkspace (as a
    // caller matching a video or a stream of pairs of one size would): no
    // fresh volume, so no page faults and no kernel zeroing of its pages.
    v2m::dense::StereoOptions o = g_base;
    auto workspace = std::make_shared<v2m::dense::SgmWorkspace>();
    m.push_back({"ours-sgm8-ws", [o, workspace](const Pair& p) { return RunOurs(p, o, workspace.get()); }});
  }
  for (StereoMethod method : {StereoMethod::kDp, StereoMethod::kLocal}) {
    v2m::dense::StereoOptions o = g_base;
    o.method = method;
    m.push_back({std::string("ours-") + v2m::dense::StereoMethodName(method), [o](const Pair& p) { return RunOurs(p, o); }});
  }
  return m;
}

long StatusKb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, n, key) == 0) return std::atol(line.c_str() + n + 1);
  return -1;
}

double Seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Child mode: one run, prints "PEAK_KB <delta>".
int ChildMemory(const std::string& pair_name, const std::string& method_name, int threads) {
  Pair p;
  if (!LoadPair(pair_name, &p)) return 1;
  cv::setNumThreads(threads);
  v2m::SetThreadCount(threads);
  for (const Method& m : Methods()) {
    if (m.name != method_name) continue;
    {
      std::ofstream reset("/proc/self/clear_refs");
      reset << "5";
    }
    const long base = StatusKb("VmRSS:");
    cv::Mat out = m.run(p);
    const long peak = StatusKb("VmHWM:");
    std::printf("PEAK_KB %ld\n", peak - base);
    return 0;
  }
  return 1;
}

double ChildPeakMb(const std::string& exe, const std::string& pair, const std::string& method, int threads) {
  std::string cmd = exe + " --child-memory " + pair + " " + method + " --threads " + std::to_string(threads);
  for (const std::string& kv : g_sets) cmd += " --set " + kv;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) return -1;
  char line[256];
  double mb = -1;
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, "PEAK_KB ", 8) == 0) mb = std::atof(line + 8) / 1024.0;
  ::pclose(f);
  return mb;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5, threads = 2;
  bool memory = true;
  std::string pairs_arg = "cones,aloe", only, json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--child-memory") {
      const std::string pair = next(), method = next();
      for (int j = i + 1; j + 1 < argc; ++j) {
        if (std::string(argv[j]) == "--threads") threads = std::atoi(argv[j + 1]);
        if (std::string(argv[j]) == "--set") SetOption(argv[j + 1]);
      }
      return ChildMemory(pair, method, threads);
    } else if (a == "--repeat") {
      repeat = std::max(1, std::atoi(next().c_str()));
    } else if (a == "--threads") {
      threads = std::atoi(next().c_str());
    } else if (a == "--pairs") {
      pairs_arg = next();
    } else if (a == "--only") {
      only = next();
    } else if (a == "--json") {
      json_path = next();
    } else if (a == "--verbose") {
      g_verbose = true;
    } else if (a == "--save") {
      g_save = next();
    } else if (a == "--set") {
      g_sets.push_back(next());
      SetOption(g_sets.back());
    } else if (a == "--no-memory") {
      memory = false;
    } else {
      std::fprintf(stderr,
                   "usage: %s [--repeat N] [--threads N] [--pairs cones,aloe] [--only m1,m2] [--json FILE] "
                   "[--no-memory] [--set key=value ...] [--save DIR]\n",
                   argv[0]);
      return 2;
    }
  }
  cv::setNumThreads(threads);
  v2m::SetThreadCount(threads);
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  std::FILE* json = json_path.empty() ? nullptr : std::fopen(json_path.c_str(), "w");
  std::printf("threads %d, simd %s, OpenCV %s, %d timed runs (median) after 1 warm-up\n", threads,
              v2m::dense::SimdLevelName(v2m::dense::ActiveSimdLevel()), CV_VERSION, repeat);

  std::stringstream ps(pairs_arg);
  std::string pair_name;
  while (std::getline(ps, pair_name, ',')) {
    Pair p;
    if (!LoadPair(pair_name, &p)) continue;
    const double cells = static_cast<double>(p.left.cols) * p.left.rows * p.labels;
    std::printf("\n%s: %dx%d, %d disparities, %.1f M cells, one uint16 volume = %.1f MB\n", p.name.c_str(),
                p.left.cols, p.left.rows, p.labels, cells / 1e6, 2 * cells / 1048576.0);
    std::printf("  %-16s %9s %9s %8s %8s %9s %9s %8s %9s %7s\n", "method", "time_ms", "MDE/s", "vs_HH", "vs_3WAY",
                "bad1_all", "bad1_val", "density", "peak_MB", "x_vol");
    std::map<std::string, double> times;
    // Warm-up of every selected method, then the timed runs interleaved
    // (round r runs each method once), so that a burst of load from other
    // processes hits all methods alike and the same-run ratios stay fair.
    std::vector<Method> selected;
    for (const Method& m : Methods())
      if (only.empty() || ("," + only + ",").find("," + m.name + ",") != std::string::npos) selected.push_back(m);
    std::vector<cv::Mat> outputs;
    for (const Method& m : selected) outputs.push_back(m.run(p));
    std::vector<std::vector<double>> runs(selected.size());
    for (int r = 0; r < repeat; ++r)
      for (std::size_t k = 0; k < selected.size(); ++k)
        runs[k].push_back(Seconds([&] { outputs[k] = selected[k].run(p); }));
    for (std::size_t k = 0; k < selected.size(); ++k) {
      const Method& m = selected[k];
      cv::Mat disparity = outputs[k];
      const std::vector<double>& t = runs[k];
      const double sec = Median(t);
      times[m.name] = sec;
      v2m::eval::DisparityEvalOptions eo;
      eo.truth_scale = p.truth_scale;
      eo.estimate_zero_is_unknown = false;  // NaN marks missing output
      const auto e = v2m::eval::EvaluateDisparity(disparity, p.truth, eo);
      const double bad_all = e.rates[1].bad_all, bad_valid = e.rates[1].bad_valid;
      // Diagnostics: the same counting away from the left border strip x < D.
      cv::Mat interior = cv::Mat::zeros(p.truth.size(), CV_8U);
      interior.colRange(std::min(p.labels, p.truth.cols), p.truth.cols).setTo(1);
      const auto ei = v2m::eval::EvaluateDisparity(disparity, p.truth, eo, interior);
      const auto es = v2m::eval::EvaluateDisparity(disparity, p.truth, eo, 1 - interior);
      if (g_verbose && m.name.rfind("ours", 0) == 0) {
        m.run(p);  // once more: the λ globals belong to the method that ran last
        std::printf("    λ1 %d λ2 %d max cost %d (C1^q %.0f, C2^q %.0f)\n", g_p1, g_p2, g_maxcost, g_c1, g_c2);
      }
      if (g_verbose)
        std::printf("    interior x >= %d: bad1_all %.2f%% bad1_valid %.2f%% density %.1f%%; strip: bad1_all %.2f%% bad1_valid "
                    "%.2f%% density %.1f%%; bad2_all %.2f%%\n",
                    p.labels, 100 * ei.rates[1].bad_all, 100 * ei.rates[1].bad_valid, 100 * ei.density,
                    100 * es.rates[1].bad_all, 100 * es.rates[1].bad_valid, 100 * es.density, 100 * e.rates[2].bad_all);
      if (g_verbose) {
        // Signed error of the valid estimates: a bias shows as an off-centre histogram.
        int hist[13] = {0};
        double sum = 0;
        long n = 0;
        for (int y = 0; y < disparity.rows; ++y)
          for (int x = 0; x < disparity.cols; ++x) {
            const double t = p.truth.at<std::uint8_t>(y, x) / p.truth_scale;
            const float d = disparity.at<float>(y, x);
            if (!(t > 0) || std::isnan(d)) continue;
            const double e = d - t;
            sum += e, ++n;
            ++hist[std::clamp(static_cast<int>(std::floor(e * 2)) + 6, 0, 12)];
          }
        std::printf("    signed error: mean %+.3f; per half pixel from -3 (permille):", n ? sum / n : 0.0);
        for (int b = 0; b < 13; ++b) std::printf(" %ld", n ? 1000L * hist[b] / n : 0L);
        std::printf("\n");
      }
      if (!g_save.empty()) {
        cv::Mat vis;
        cv::Mat d = disparity.clone();
        cv::patchNaNs(d, 0);
        d.convertTo(vis, CV_8U, 255.0 / p.labels);
        cv::imwrite((fs::path(g_save) / (p.name + "_" + m.name + ".png")).string(), vis);
      }
      const double peak = memory ? ChildPeakMb(exe, p.name, m.name, threads) : -1;
      const double vol_mb = 2 * cells / 1048576.0;
      auto ratio = [&](const char* ref) { return times.count(ref) ? times[ref] / sec : 0.0; };
      std::printf("  %-16s %9.1f %9.0f %8.2f %8.2f %8.2f%% %8.2f%% %7.1f%% %9.1f %7.2f\n", m.name.c_str(), 1e3 * sec,
                  cells / sec / 1e6, ratio("opencv-hh"), ratio("opencv-3way"), 100 * bad_all, 100 * bad_valid,
                  100 * e.density, peak, peak > 0 ? peak / vol_mb : 0.0);
      std::fflush(stdout);
      if (json)
        std::fprintf(json,
                     "{\"pair\":\"%s\",\"method\":\"%s\",\"width\":%d,\"height\":%d,\"labels\":%d,\"threads\":%d,"
                     "\"time_s\":%.6f,\"times_s\":[%s],\"mde_per_s\":%.1f,\"vs_hh\":%.3f,\"vs_3way\":%.3f,"
                     "\"bad1_all\":%.5f,\"bad1_valid\":%.5f,\"density\":%.5f,\"peak_mb\":%.2f,\"volume_mb\":%.2f}\n",
                     p.name.c_str(), m.name.c_str(), p.left.cols, p.left.rows, p.labels, threads, sec,
                     [&] {
                       std::string s;
                       for (double v : t) {
                         if (!s.empty()) s += ',';
                         s += std::to_string(v);
                       }
                       return s;
                     }()
                         .c_str(),
                     cells / sec / 1e6, ratio("opencv-hh"), ratio("opencv-3way"), bad_all, bad_valid, e.density,
                     peak, vol_mb);
    }
  }
  if (json) std::fclose(json);
  return 0;
}
