#include "v2m/sfm/klt_tracker.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"

#include <Eigen/LU>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace v2m::sfm {
namespace {

void Require(bool ok, const char* field, const std::string& value, const char* expected) {
  if (!ok) throw InvalidArgument(std::string("TrackerOptions.") + field + " = " + value + ": expected " + expected);
}

double Distance(const cv::Point2f& a, const cv::Point2f& b) { return std::hypot(a.x - b.x, a.y - b.y); }

bool Inside(const cv::Point2f& p, int width, int height, double border) {
  return p.x >= border && p.y >= border && p.x <= width - 1 - border && p.y <= height - 1 - border;
}

float Median(std::vector<float> v) {
  if (v.empty()) return 0.f;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

Rgb8 ColourAt(const cv::Mat& image, const cv::Point2f& p) {
  const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, image.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, image.rows - 1);
  if (image.channels() == 1) {
    const std::uint8_t g = image.at<std::uint8_t>(y, x);
    return Rgb8(g, g, g);
  }
  const std::uint8_t* bgr = image.ptr<std::uint8_t>(y) + static_cast<std::ptrdiff_t>(x) * image.channels();
  return Rgb8(bgr[2], bgr[1], bgr[0]);
}

std::uint64_t PairSeed(int a, int b) {
  return (static_cast<std::uint64_t>(a) << 32) ^ static_cast<std::uint64_t>(static_cast<std::uint32_t>(b)) ^
         0x5f3759dfull;
}

// ---- Affine refinement against the first observation's template --------
//
// Translational KLT frame to frame is biased where consecutive keyframes
// rotate, zoom or shear a window (6° per keyframe on the synthetic orbit:
// 0.4 px median at 640 × 480 even when started at the truth) and the bias
// accumulates along a track. The refinement fits, at full resolution, an
// affine warp plus a gain and an offset (exposure changes) of the patch
// around the track's first observation to the current keyframe (Shi and
// Tomasi's feature monitoring), so that every observation of a track is the
// same scene point and an occluded or drifted track fails the correlation.

struct AffineFit {
  bool ok = false;
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  Vec2d t = Vec2d::Zero();
  double ncc = 0;
};

// The patch around `centre` with its steepest-descent images for the affine
// warp (central differences of a patch one pixel larger), gain and offset
// projected out, and the inverse of their Hessian.
AffineTemplate MakeTemplate(const cv::Mat& grey, const cv::Point2f& centre, int radius) {
  const int side = 2 * radius + 1, n = side * side;
  cv::Mat big;
  cv::getRectSubPix(grey, cv::Size(side + 2, side + 2), centre, big, CV_32F);
  AffineTemplate tf;
  tf.patch.resize(n);
  std::vector<double> sd(6 * static_cast<std::size_t>(n));
  double mean = 0;
  for (int j = 0, k = 0; j < side; ++j)
    for (int i = 0; i < side; ++i, ++k) {
      tf.patch[k] = big.at<float>(j + 1, i + 1);
      mean += tf.patch[k];
      const double gx = 0.5 * (big.at<float>(j + 1, i + 2) - big.at<float>(j + 1, i));
      const double gy = 0.5 * (big.at<float>(j + 2, i + 1) - big.at<float>(j, i + 1));
      const double dx = i - radius, dy = j - radius;
      const double row[6] = {gx * dx, gx * dy, gy * dx, gy * dy, gx, gy};
      std::copy(row, row + 6, sd.begin() + 6 * k);
    }
  mean /= n;
  // Orthonormal appearance basis: the constant and the centred template.
  std::vector<double> e2(n);
  double norm2 = 0;
  for (int k = 0; k < n; ++k) norm2 += (e2[k] = tf.patch[k] - mean) * e2[k];
  if (!(norm2 > 0)) return tf;
  for (double& v : e2) v /= std::sqrt(norm2);
  const double e1 = 1 / std::sqrt(static_cast<double>(n));
  for (int q = 0; q < 6; ++q) {
    double d1 = 0, d2 = 0;
    for (int k = 0; k < n; ++k) {
      d1 += sd[6 * k + q] * e1;
      d2 += sd[6 * k + q] * e2[k];
    }
    for (int k = 0; k < n; ++k) sd[6 * k + q] -= d1 * e1 + d2 * e2[k];
  }
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Map<const Eigen::Matrix<double, 6, 1>> s(sd.data() + 6 * k);
    H += s * s.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(H);
  if (!lu.isInvertible()) return tf;
  tf.inverse_hessian = lu.inverse();
  tf.sd.assign(sd.begin(), sd.end());
  tf.valid = tf.inverse_hessian.allFinite();
  return tf;
}

// Samples the patch warped by (A, t) into `out` (bilinear, float); false
// when a corner of the warped patch leaves the image (the patch is convex,
// so its corners bound it, and no pixel needs its own test).
bool SampleWarpedPatch(const cv::Mat& grey, const Eigen::Matrix2d& A, const Vec2d& t, int radius, float* out) {
  const double xmax = grey.cols - 1, ymax = grey.rows - 1;
  for (int sy : {-radius, radius})
    for (int sx : {-radius, radius}) {
      const Vec2d c = t + A * Vec2d(sx, sy);
      if (!(c.x() >= 0 && c.y() >= 0 && c.x() < xmax && c.y() < ymax)) return false;
    }
  const int side = 2 * radius + 1;
  const std::size_t step = grey.step1();
  const std::uint8_t* data = grey.ptr<std::uint8_t>(0);
  for (int j = 0, k = 0; j < side; ++j) {
    // The row's first sample and its increment along i, in double so that
    // the positions do not drift across the row.
    const Vec2d row = t + A * Vec2d(-radius, j - radius);
    const double ax = A(0, 0), ay = A(1, 0);
    for (int i = 0; i < side; ++i, ++k) {
      const double x = row.x() + ax * i, y = row.y() + ay * i;
      // Clamped against rounding at the corners (the test above is exact only for them).
      const int x0 = std::clamp(static_cast<int>(x), 0, grey.cols - 2);
      const int y0 = std::clamp(static_cast<int>(y), 0, grey.rows - 2);
      const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
      const std::uint8_t* r0 = data + y0 * step + x0;
      const std::uint8_t* r1 = r0 + step;
      out[k] = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
    }
  }
  return true;
}

// Inverse compositional Gauss–Newton with the appearance projected out
// (Baker & Matthews, "Lucas–Kanade 20 years on", §4.4 and part 3): the
// steepest-descent images of the template are made orthogonal to the
// constant and to the template itself, so gain and offset drop out, and the
// Hessian is the template's own (MakeTemplate, computed once per track).
// Per iteration: sample the image at the warped offsets, Δp = H⁻¹ Σ SD·e,
// W ← W ∘ W(Δp)⁻¹. Converged when the centre moves by less than 0.002 px.
// The samples are floats and the patch is tested against the image once per
// iteration (its corners), not per pixel (the fit was a quarter of the
// tracker's CPU time, KLT the rest). The correlation is that of the last
// iteration's samples (the warp moved by < 0.002 px since).
AffineFit FitAffine(const cv::Mat& grey, const AffineTemplate& tf, int radius, const Eigen::Matrix2d& A0,
                    const Vec2d& t0, double min_ncc) {
  AffineFit fit;
  fit.A = A0;
  fit.t = t0;
  const int side = 2 * radius + 1, n = side * side;
  std::vector<float> warped(n);
  constexpr int kIterations = 20;
  if (!tf.valid) return fit;
  const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, 6, Eigen::RowMajor>> sd(tf.sd.data(), n, 6);
  const Eigen::Map<const Eigen::VectorXf> patch(tf.patch.data(), n);
  const Eigen::Map<Eigen::VectorXf> w(warped.data(), n);
  for (int it = 0; it < kIterations && !fit.ok; ++it) {
    if (!SampleWarpedPatch(grey, fit.A, fit.t, radius, warped.data())) return fit;
    const Eigen::Matrix<float, 6, 1> b = sd.transpose() * (w - patch);
    const Eigen::Matrix<double, 6, 1> dp = tf.inverse_hessian * b.cast<double>();
    if (!dp.allFinite()) return fit;
    Eigen::Matrix2d Md;
    Md << 1 + dp(0), dp(1), dp(2), 1 + dp(3);
    const Eigen::Matrix2d Mi = Md.inverse();
    const Vec2d old_t = fit.t;
    fit.A = fit.A * Mi;
    fit.t = fit.t - fit.A * dp.segment<2>(4);
    fit.ok = (fit.t - old_t).norm() < 0.002;
  }
  const double det = fit.A.determinant();
  if (!fit.ok || !(det > 0.25 && det < 4)) {
    fit.ok = false;
    return fit;
  }
  // Normalised cross-correlation of the template and the warped patch.
  const double st = patch.cast<double>().sum(), si = w.cast<double>().sum();
  const double stt = patch.cast<double>().squaredNorm(), sii = w.cast<double>().squaredNorm();
  const double sti = patch.cast<double>().dot(w.cast<double>());
  const double vt = stt - st * st / n, vi = sii - si * si / n;
  fit.ncc = vt > 0 && vi > 0 ? (sti - st * si / n) / std::sqrt(vt * vi) : 0;
  fit.ok = fit.ncc >= min_ncc;
  return fit;
}

}  // namespace

int TrackerOptions::PyramidLevelsFor(int width, int height) const {
  if (pyramid_levels > 0) return pyramid_levels;
  int levels = 0;
  while (levels < 8 && (std::min(width, height) >> (levels + 1)) >= 2 * window_size) ++levels;
  return levels;
}

void TrackerOptions::Check() const {
  detection.Check();
  reacquisition.Check();
  Require(window_size >= 5 && window_size % 2 == 1, "window_size", std::to_string(window_size), "odd and >= 5");
  Require(pyramid_levels >= 0 && pyramid_levels <= 8, "pyramid_levels", std::to_string(pyramid_levels),
          "in [0, 8] (0 = automatic)");
  Require(max_iterations >= 1, "max_iterations", std::to_string(max_iterations), ">= 1");
  Require(std::isfinite(epsilon_px) && epsilon_px > 0, "epsilon_px", std::to_string(epsilon_px), "> 0");
  Require(std::isfinite(max_forward_backward_px) && max_forward_backward_px > 0, "max_forward_backward_px",
          std::to_string(max_forward_backward_px), "> 0");
  Require(affine_window_size >= 5 && affine_window_size % 2 == 1, "affine_window_size",
          std::to_string(affine_window_size), "odd and >= 5");
  Require(min_correlation > -1 && min_correlation < 1, "min_correlation", std::to_string(min_correlation),
          "in (-1, 1)");
  Require(std::isfinite(max_affine_correction_px) && max_affine_correction_px > 0, "max_affine_correction_px",
          std::to_string(max_affine_correction_px), "> 0");
  Require(std::isfinite(border_px) && border_px >= 0, "border_px", std::to_string(border_px), ">= 0");
  Require(std::isfinite(epipolar_threshold_px) && epipolar_threshold_px >= 0, "epipolar_threshold_px",
          std::to_string(epipolar_threshold_px), ">= 0 (0 = off)");
  Require(min_track_length >= 1, "min_track_length", std::to_string(min_track_length), ">= 1");
}

SequenceTracker::SequenceTracker(const TrackerOptions& options) : options_(options) { options_.Check(); }

SequenceTracker::~SequenceTracker() = default;

void SequenceTracker::CheckFrame(const cv::Mat& image, const std::string& name) const {
  if (finished_) throw InvalidArgument("SequenceTracker: frame " + name + " given after Finish()");
  if (image.empty()) throw InvalidArgument("frame " + name + ": empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    throw InvalidArgument("frame " + name + ": expected an 8-bit grey, BGR or BGRA image, got " +
                          std::to_string(image.channels()) + " channel(s) of OpenCV depth " +
                          std::to_string(image.depth()));
  if (!frame_names_.empty() && (image.cols != width_ || image.rows != height_))
    throw InvalidArgument("frame " + name + " is " + SizeText(image.cols, image.rows) + " but the sequence is " +
                          SizeText(width_, height_) + " (frame " + frame_names_.front() + ")");
}

void SequenceTracker::AddFrame(const cv::Mat& image, const std::string& name) {
  CheckFrame(image, name);
  if (frame_names_.empty()) {
    width_ = image.cols;
    height_ = image.rows;
    levels_ = options_.PyramidLevelsFor(width_, height_);
  }
  Keyframe cur;
  cur.index = static_cast<int>(frame_names_.size());
  if (image.channels() == 1)
    cur.grey = image.clone();
  else
    cv::cvtColor(image, cur.grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  const cv::Size window(options_.window_size, options_.window_size);
  cv::buildOpticalFlowPyramid(cur.grey, cur.pyramid, window, levels_, true);
  frame_names_.push_back(name);

  FrameTrackStats stats;
  stats.name = name;
  if (!recent_.empty()) TrackIntoFrame(recent_.back(), cur, stats);
  const int gap = options_.reacquisition.max_gap_frames;
  lost_.erase(std::remove_if(lost_.begin(), lost_.end(), [&](const LostTrack& t) { return t.frame < cur.index - gap; }),
              lost_.end());
  StartOrReacquire(cur, image, stats);
  stats.alive = static_cast<int>(live_.size());
  stats_.push_back(stats);

  recent_.push_back(std::move(cur));
  const int keep = options_.reacquisition.enabled ? gap : 1;
  while (static_cast<int>(recent_.size()) > keep) recent_.pop_front();
}

void SequenceTracker::TrackIntoFrame(const Keyframe& prev, const Keyframe& cur, FrameTrackStats& stats) {
  if (live_.empty()) return;
  // Start each track from its own last displacement; tracks without one
  // (new, re-acquired) from the median of the others.
  std::vector<float> dx, dy;
  for (const LiveTrack& t : live_)
    if (t.has_step) {
      dx.push_back(t.step.x);
      dy.push_back(t.step.y);
    }
  const cv::Point2f median_step(Median(dx), Median(dy));
  std::vector<cv::Point2f> from, to, back;
  for (const LiveTrack& t : live_) {
    from.push_back(t.pos);
    to.push_back(t.pos + (t.has_step ? t.step : median_step));
  }
  back = from;
  const cv::Size window(options_.window_size, options_.window_size);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options_.max_iterations,
                                  options_.epsilon_px);
  std::vector<std::uint8_t> status, status_back;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(prev.pyramid, cur.pyramid, from, to, status, error, window, levels_, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  cv::calcOpticalFlowPyrLK(cur.pyramid, prev.pyramid, to, back, status_back, error, window, levels_, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);

  std::vector<std::uint8_t> converged(live_.size(), 0), refined(live_.size(), 0);
  ParallelFor(0, static_cast<std::int64_t>(live_.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      converged[i] = status[i] && status_back[i] && Distance(back[i], from[i]) <= options_.max_forward_backward_px;
      if (converged[i]) refined[i] = RefineByAppearance(cur, live_[i].appearance, to[i]);
    }
  });
  std::vector<int> survivors;
  for (std::size_t i = 0; i < live_.size(); ++i)
    if (refined[i] && Inside(to[i], width_, height_, options_.border_px)) survivors.push_back(static_cast<int>(i));

  // The epipolar check needs enough tracks for a meaningful fit; with too
  // few (or no model) it does not judge.
  if (options_.epipolar_threshold_px > 0 && static_cast<int>(survivors.size()) >= options_.reacquisition.min_correspondences) {
    std::vector<cv::Point2f> a, b;
    for (int i : survivors) {
      a.push_back(from[i]);
      b.push_back(to[i]);
    }
    const std::vector<bool> inlier = EpipolarInliers(a, b, options_.epipolar_threshold_px, PairSeed(cur.index, prev.index));
    if (std::find(inlier.begin(), inlier.end(), true) != inlier.end()) {
      std::vector<int> kept;
      for (std::size_t k = 0; k < survivors.size(); ++k)
        if (inlier[k]) kept.push_back(survivors[k]);
      survivors = std::move(kept);
    }
  }

  std::vector<bool> survived(live_.size(), false);
  std::vector<LiveTrack> next;
  for (int i : survivors) {
    survived[i] = true;
    LiveTrack t = std::move(live_[i]);
    t.step = to[i] - t.pos;
    t.has_step = true;
    t.pos = to[i];
    tracks_[t.id].observations.push_back({cur.index, Vec2d(t.pos.x, t.pos.y)});
    next.push_back(std::move(t));
  }
  stats.tracked = static_cast<int>(next.size());
  stats.lost = static_cast<int>(live_.size() - next.size());

  if (options_.reacquisition.enabled && stats.lost > 0) {
    std::vector<cv::Point2f> ends;
    std::vector<int> ids, lost_rows;
    for (std::size_t i = 0; i < live_.size(); ++i)
      if (!survived[i]) {
        ends.push_back(live_[i].pos);
        ids.push_back(live_[i].id);
        lost_rows.push_back(static_cast<int>(i));
      }
    std::vector<int> described;
    const cv::Mat descriptors = DescribePoints(prev.grey, ends, &described);
    for (int r = 0; r < descriptors.rows; ++r)
      lost_.push_back({ids[described[r]], prev.index, ends[described[r]], descriptors.row(r).clone(),
                       std::move(live_[lost_rows[described[r]]].appearance), !converged[lost_rows[described[r]]]});
  }
  live_ = std::move(next);
}

bool SequenceTracker::RefineByAppearance(const Keyframe& cur, Appearance& appearance, cv::Point2f& pos) const {
  if (!options_.refine_affine) return true;
  const AffineFit fit = FitAffine(cur.grey, appearance.reference,
                                  options_.affine_window_size / 2, appearance.warp, Vec2d(pos.x, pos.y),
                                  options_.min_correlation);
  if (!fit.ok || (fit.t - Vec2d(pos.x, pos.y)).norm() > options_.max_affine_correction_px) return false;
  appearance.warp = fit.A;
  pos = cv::Point2f(static_cast<float>(fit.t.x()), static_cast<float>(fit.t.y()));
  return true;
}

const SequenceTracker::Keyframe* SequenceTracker::FindKeyframe(int index) const {
  for (const Keyframe& k : recent_)
    if (k.index == index) return &k;
  return nullptr;
}

void SequenceTracker::StartOrReacquire(const Keyframe& cur, const cv::Mat& image, FrameTrackStats& stats) {
  std::vector<cv::Point2f> live_pos;
  for (const LiveTrack& t : live_) live_pos.push_back(t.pos);
  const std::vector<cv::Point2f> corners = DetectGridCorners(cur.grey, live_pos, options_.detection);
  std::vector<cv::Point2f> guided;
  const std::vector<int> continued = Reacquire(cur, corners, guided);
  stats.reacquired = static_cast<int>(guided.size());
  const double min_distance = options_.detection.min_distance_px;
  for (std::size_t c = 0; c < corners.size(); ++c) {
    if (continued[c] >= 0) {
      ++stats.reacquired;
      continue;
    }
    // A corner on a track re-acquired without it would start a duplicate.
    if (std::any_of(guided.begin(), guided.end(),
                    [&](const cv::Point2f& g) { return Distance(g, corners[c]) < min_distance; }))
      continue;
    const int id = static_cast<int>(tracks_.size());
    Track track;
    track.observations.push_back({cur.index, Vec2d(corners[c].x, corners[c].y)});
    track.color = ColourAt(image, corners[c]);
    tracks_.push_back(std::move(track));
    Appearance appearance;
    if (options_.refine_affine)
      appearance.reference = MakeTemplate(cur.grey, corners[c], options_.affine_window_size / 2);
    live_.push_back({id, corners[c], cv::Point2f(), false, std::move(appearance)});
    ++stats.created;
  }
}

// KLT from the lost tracks' keyframe `src` to `cur`, started at `guess`,
// then the forward–backward check and the affine refinement. On success
// guess[k] holds the refined position and `appearance[k]` the new warp.
std::vector<bool> SequenceTracker::TrackFrom(const Keyframe& src, const Keyframe& cur,
                                             const std::vector<cv::Point2f>& from, std::vector<cv::Point2f>& guess,
                                             std::vector<Appearance>& appearance, int levels) const {
  std::vector<bool> ok(from.size(), false);
  if (from.empty()) return ok;
  const cv::Size window(options_.window_size, options_.window_size);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options_.max_iterations,
                                  options_.epsilon_px);
  std::vector<cv::Point2f> back = from;
  std::vector<std::uint8_t> status, status_back;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(src.pyramid, cur.pyramid, from, guess, status, error, window, levels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  cv::calcOpticalFlowPyrLK(cur.pyramid, src.pyramid, guess, back, status_back, error, window, levels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<std::uint8_t> passed(from.size(), 0);  // not vector<bool>: written in parallel
  ParallelFor(0, static_cast<std::int64_t>(from.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t k = b; k < e; ++k)
      passed[k] = status[k] && status_back[k] && Distance(back[k], from[k]) <= options_.max_forward_backward_px &&
                  RefineByAppearance(cur, appearance[k], guess[k]) &&
                  Inside(guess[k], width_, height_, options_.border_px);
  });
  std::copy(passed.begin(), passed.end(), ok.begin());
  return ok;
}

void SequenceTracker::ContinueLostTrack(LostTrack& lost, const cv::Point2f& pos, Appearance appearance, int frame) {
  tracks_[lost.id].observations.push_back({frame, Vec2d(pos.x, pos.y)});
  const float gap = static_cast<float>(frame - lost.frame);
  live_.push_back({lost.id, pos, (pos - lost.pos) / gap, true, std::move(appearance)});
}

// Correspondences source ↔ current of the live tracks observed in both.
void SequenceTracker::BridgingTracks(int source, std::vector<cv::Point2f>& a, std::vector<cv::Point2f>& b) const {
  for (const LiveTrack& t : live_) {
    const std::vector<Observation>& obs = tracks_[t.id].observations;
    for (auto it = obs.rbegin(); it != obs.rend() && it->frame >= source; ++it)
      if (it->frame == source) {
        a.emplace_back(static_cast<float>(it->pixel.x()), static_cast<float>(it->pixel.y()));
        b.push_back(t.pos);
      }
  }
}

// For each corner, the id of the lost track it continues, or −1; guided
// continuations (no corner) go to `guided`. Continued tracks are appended
// to live_ and removed from lost_.
std::vector<int> SequenceTracker::Reacquire(const Keyframe& cur, const std::vector<cv::Point2f>& corners,
                                            std::vector<cv::Point2f>& guided) {
  std::vector<int> continued(corners.size(), -1);
  const ReacquisitionOptions& ro = options_.reacquisition;
  if (!ro.enabled || lost_.empty()) return continued;
  std::vector<int> corner_of_row;
  const cv::Mat corner_descriptors = DescribePoints(cur.grey, corners, &corner_of_row);
  std::vector<bool> taken(lost_.size(), false);
  // The most recent keyframe first: the shortest gap is the most reliable.
  for (int source = cur.index - 1; source >= cur.index - ro.max_gap_frames && source >= 0; --source) {
    const Keyframe* src = FindKeyframe(source);
    if (src == nullptr) continue;
    std::vector<int> lost_rows;
    cv::Mat query;
    for (std::size_t i = 0; i < lost_.size(); ++i)
      if (lost_[i].frame == source) {
        lost_rows.push_back(static_cast<int>(i));
        query.push_back(lost_[i].descriptor);
      }
    if (lost_rows.empty()) continue;
    std::vector<int> train_rows;
    cv::Mat train;
    for (int r = 0; r < corner_descriptors.rows; ++r)
      if (continued[corner_of_row[r]] < 0) {
        train_rows.push_back(r);
        train.push_back(corner_descriptors.row(r));
      }
    const std::vector<DescriptorMatch> matches = MatchDescriptors(query, train, ro);

    // 1. Descriptor matches that fit the epipolar geometry with the tracks
    //    bridging the gap, refined from the old keyframe.
    std::vector<cv::Point2f> a, b;
    BridgingTracks(source, a, b);
    const std::size_t anchors = a.size();
    for (const DescriptorMatch& m : matches) {
      a.push_back(lost_[lost_rows[m.query]].pos);
      b.push_back(corners[corner_of_row[train_rows[m.train]]]);
    }
    if (static_cast<int>(a.size()) < ro.min_correspondences) continue;
    const std::vector<bool> inlier = EpipolarInliers(a, b, ro.epipolar_threshold_px, PairSeed(cur.index, source));
    std::vector<cv::Point2f> from, to;
    std::vector<Appearance> appearance;
    std::vector<int> match_of;
    for (std::size_t k = 0; k < matches.size(); ++k)
      if (inlier[anchors + k]) {
        from.push_back(a[anchors + k]);
        to.push_back(b[anchors + k]);
        appearance.push_back(lost_[lost_rows[matches[k].query]].appearance);
        match_of.push_back(static_cast<int>(k));
      }
    const std::vector<cv::Point2f> matched = to;
    const std::vector<bool> ok = TrackFrom(*src, cur, from, to, appearance, std::min(levels_, 1));
    std::vector<cv::Point2f> va(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(anchors));
    std::vector<cv::Point2f> vb(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(anchors));
    for (std::size_t k = 0; k < from.size(); ++k) {
      if (!ok[k] || Distance(to[k], matched[k]) > ro.max_refinement_shift_px) continue;
      const DescriptorMatch& m = matches[match_of[k]];
      const int lost_index = lost_rows[m.query];
      continued[corner_of_row[train_rows[m.train]]] = lost_[lost_index].id;
      taken[lost_index] = true;
      ContinueLostTrack(lost_[lost_index], to[k], std::move(appearance[k]), cur.index);
      va.push_back(from[k]);
      vb.push_back(to[k]);
    }
    // 2. The other lost tracks of this keyframe, where their verified
    //    neighbours say they went.
    GuidedReacquire(*src, cur, lost_rows, va, vb, taken, guided);
  }
  std::vector<LostTrack> still_lost;
  for (std::size_t i = 0; i < lost_.size(); ++i)
    if (!taken[i]) still_lost.push_back(std::move(lost_[i]));
  lost_ = std::move(still_lost);
  return continued;
}

// Guided re-acquisition: a lost track is looked for at its position moved
// by the median displacement of its nearest verified correspondences
// (va ↔ vb: bridging tracks and descriptor re-acquisitions), tracked from
// its keyframe like a live track, and kept if it fits the epipolar
// geometry of the verified correspondences.
void SequenceTracker::GuidedReacquire(const Keyframe& src, const Keyframe& cur, const std::vector<int>& lost_rows,
                                      const std::vector<cv::Point2f>& va, const std::vector<cv::Point2f>& vb,
                                      std::vector<bool>& taken, std::vector<cv::Point2f>& guided) {
  const ReacquisitionOptions& ro = options_.reacquisition;
  if (static_cast<int>(va.size()) < ro.min_correspondences) return;
  constexpr int kNeighbours = 8;
  std::vector<int> rows;
  std::vector<cv::Point2f> from, to;
  std::vector<Appearance> appearance;
  std::vector<std::pair<float, int>> near(va.size());
  for (int row : lost_rows) {
    if (taken[row]) continue;
    const cv::Point2f p = lost_[row].pos;
    for (std::size_t k = 0; k < va.size(); ++k) near[k] = {static_cast<float>(Distance(p, va[k])), static_cast<int>(k)};
    const int n = std::min<int>(kNeighbours, static_cast<int>(near.size()));
    std::partial_sort(near.begin(), near.begin() + n, near.end());
    std::vector<float> dx, dy;
    for (int k = 0; k < n; ++k) {
      dx.push_back(vb[near[k].second].x - va[near[k].second].x);
      dy.push_back(vb[near[k].second].y - va[near[k].second].y);
    }
    const cv::Point2f guess = p + cv::Point2f(Median(dx), Median(dy));
    if (!Inside(guess, width_, height_, options_.border_px)) continue;
    // Lost from the previous keyframe although KLT converged there (the
    // appearance, border or epipolar check failed): KLT from the same
    // keyframe would find the same place again. (Measured on the flight: of
    // the guided attempts from the previous keyframe 3 % succeeded, most of
    // them after a KLT failure.)
    if (src.index == cur.index - 1 && !lost_[row].klt_failed) continue;
    rows.push_back(row);
    from.push_back(p);
    to.push_back(guess);
    appearance.push_back(lost_[row].appearance);
  }
  const std::vector<bool> ok = TrackFrom(src, cur, from, to, appearance, std::min(levels_, 2));
  // A lost track that a live one already follows again (a corner started
  // on it after the loss) is not continued: that would duplicate the point.
  // (Half the corner distance: neighbouring points may come that close.)
  const double min_distance = 0.5 * options_.detection.min_distance_px;
  auto followed = [&](const cv::Point2f& p) {
    return std::any_of(live_.begin(), live_.end(), [&](const LiveTrack& t) { return Distance(t.pos, p) < min_distance; });
  };
  std::vector<cv::Point2f> a = va, b = vb;
  std::vector<int> candidate;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (ok[k] && !followed(to[k])) {
      a.push_back(from[k]);
      b.push_back(to[k]);
      candidate.push_back(static_cast<int>(k));
    }
  if (candidate.empty()) return;
  const std::vector<bool> inlier = EpipolarInliers(a, b, ro.epipolar_threshold_px, PairSeed(cur.index, src.index) + 1);
  for (std::size_t c = 0; c < candidate.size(); ++c) {
    if (!inlier[va.size() + c]) continue;
    const int k = candidate[c];
    taken[rows[k]] = true;
    ContinueLostTrack(lost_[rows[k]], to[k], std::move(appearance[k]), cur.index);
    guided.push_back(to[k]);
  }
}

TrackSet SequenceTracker::Finish() {
  TrackSet set;
  set.width = width_;
  set.height = height_;
  set.frame_names = frame_names_;
  for (Track& t : tracks_)
    if (static_cast<int>(t.observations.size()) >= options_.min_track_length) set.tracks.push_back(std::move(t));
  finished_ = true;
  tracks_.clear();
  live_.clear();
  lost_.clear();
  recent_.clear();
  return set;
}

}  // namespace v2m::sfm
