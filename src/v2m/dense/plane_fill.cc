#include "v2m/dense/plane_fill.h"

#include "v2m/core/error.h"

#include <Eigen/Dense>
#include <opencv2/ximgproc/segmentation.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <random>

namespace v2m::dense {

void PlaneFillOptions::Check() const {
  if (min_confirmations < 1) throw InvalidArgument("plane fill: min_confirmations must be ≥ 1");
  if (!(segment_k > 0) || !(segment_sigma >= 0) || min_segment < 1)
    throw InvalidArgument("plane fill: need segment_k > 0, segment_sigma ≥ 0, min_segment ≥ 1");
  if (max_planes < 1) throw InvalidArgument("plane fill: max_planes must be ≥ 1");
  if (!(inlier_tolerance > 0 && inlier_tolerance < 1)) throw InvalidArgument("plane fill: inlier_tolerance must be in (0, 1)");
  if (min_inliers < 3) throw InvalidArgument("plane fill: min_inliers must be ≥ 3");
  if (!(min_share > 0 && min_share <= 1)) throw InvalidArgument("plane fill: min_share must be in (0, 1]");
  if (boundary_px < 0) throw InvalidArgument("plane fill: boundary_px must be ≥ 0");
  if (iterations < 1) throw InvalidArgument("plane fill: iterations must be ≥ 1");
  if (!(fill_confidence >= 0 && fill_confidence <= 1)) throw InvalidArgument("plane fill: fill_confidence must be in [0, 1]");
}

namespace {

// 1/d = a·x + b·y + c.
struct InversePlane {
  double a = 0, b = 0, c = 0;
  double At(double x, double y) const { return a * x + b * y + c; }
};

struct Sample {
  int x, y;
  double inv;  // 1 / depth
};

bool Inlier(const InversePlane& p, const Sample& s, double tolerance) {
  return std::abs(p.At(s.x, s.y) - s.inv) <= tolerance * s.inv;
}

// Least squares through the samples (centred coordinates: pixel positions are
// hundreds, inverse depths fractions).
bool FitPlane(const std::vector<Sample>& s, const std::vector<int>& idx, InversePlane* out) {
  double mx = 0, my = 0;
  for (int i : idx) mx += s[i].x, my += s[i].y;
  mx /= static_cast<double>(idx.size()), my /= static_cast<double>(idx.size());
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d q(s[i].x - mx, s[i].y - my, 1);
    A += q * q.transpose(), r += q * s[i].inv;
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
  if (lu.rank() < 3) return false;
  const Eigen::Vector3d p = lu.solve(r);
  *out = {p.x(), p.y(), p.z() - p.x() * mx - p.y() * my};
  return std::isfinite(out->a) && std::isfinite(out->b) && std::isfinite(out->c);
}

// The best of `iterations` planes through 3 random samples of `left`, refitted
// to its inliers; returns the inliers (empty: none found).
std::vector<int> Ransac(const std::vector<Sample>& s, const std::vector<int>& left, const PlaneFillOptions& o,
                        std::mt19937& rng, InversePlane* plane) {
  std::uniform_int_distribution<int> pick(0, static_cast<int>(left.size()) - 1);
  std::vector<int> best;
  for (int it = 0; it < o.iterations; ++it) {
    const std::vector<int> three = {left[pick(rng)], left[pick(rng)], left[pick(rng)]};
    InversePlane p;
    if (three[0] == three[1] || three[1] == three[2] || three[0] == three[2] || !FitPlane(s, three, &p)) continue;
    std::vector<int> in;
    for (int i : left)
      if (Inlier(p, s[i], o.inlier_tolerance)) in.push_back(i);
    if (in.size() > best.size()) best = std::move(in);
  }
  if (best.size() < 3 || !FitPlane(s, best, plane)) return {};
  std::vector<int> in;
  for (int i : left)
    if (Inlier(*plane, s[i], o.inlier_tolerance)) in.push_back(i);
  return in;
}

struct SegmentPlane {
  InversePlane plane;
  double inv_min = 0, inv_max = 0;  // the inliers' inverse depths
  double confidence = 0;            // mean confidence of the inliers
};

// Up to n of the plane's inliers inside segment s, evenly spaced.
std::vector<PixelDepth> SupportSample(const std::vector<Sample>& smp, const std::vector<int>& in, const int* seg,
                                      int W, int s, int n) {
  std::vector<PixelDepth> own;
  for (int i : in)
    if (seg[static_cast<std::size_t>(smp[i].y) * W + smp[i].x] == s)
      own.push_back({smp[i].x, smp[i].y, static_cast<float>(1.0 / smp[i].inv)});
  if (static_cast<int>(own.size()) <= n) return own;
  std::vector<PixelDepth> out;
  for (int k = 0; k < n; ++k) out.push_back(own[own.size() * static_cast<std::size_t>(k) / n]);
  return out;
}

}  // namespace

cv::Mat SegmentImage(const cv::Mat& image, const PlaneFillOptions& o) {
  cv::Mat labels;
  cv::ximgproc::segmentation::createGraphSegmentation(o.segment_sigma, static_cast<float>(o.segment_k), o.min_segment)
      ->processImage(image, labels);
  return labels;
}

PlaneFillStats FillPlanes(const cv::Mat& image, const std::vector<std::uint8_t>& confirmations, DepthMap& depth,
                          const PlaneFillOptions& o, std::vector<std::uint8_t>* filled,
                          std::vector<std::vector<PixelDepth>>* plane_support, int support_samples) {
  o.Check();
  const int W = depth.width(), H = depth.height();
  const std::size_t N = static_cast<std::size_t>(W) * H;
  if (image.cols != W || image.rows != H || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw InvalidArgument("plane fill: the image must be 8-bit grey or BGR of the depth map's size " +
                          SizeText(W, H));
  if (confirmations.size() != N) throw InvalidArgument("plane fill: one confirmation count per pixel expected");
  std::vector<float>& d = depth.depth();
  std::vector<float>& conf = depth.confidence();
  if (filled) filled->assign(N, 0);
  if (plane_support && support_samples < 1) throw InvalidArgument("plane fill: support_samples must be ≥ 1");
  if (plane_support) plane_support->clear();

  const cv::Mat labels = SegmentImage(image, o);
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  const int segments = static_cast<int>(max_label) + 1;
  const int* seg = labels.ptr<int>();

  // Reliable samples per segment, in raster order: its own confirmed pixels
  // and those up to boundary_px outside it (a textureless segment has its
  // support on its edges).
  std::vector<std::vector<Sample>> samples(segments);
  const int r = o.boundary_px;
  const int offsets[8][2] = {{-r, 0}, {r, 0}, {0, -r}, {0, r}, {-r, -r}, {r, -r}, {-r, r}, {r, r}};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      if (!(d[i] > 0 && confirmations[i] >= o.min_confirmations)) continue;
      const Sample smp{x, y, 1.0 / d[i]};
      samples[seg[i]].push_back(smp);
      int added[8], n_added = 0;
      for (int k = 0; k < (r > 0 ? 8 : 0); ++k) {
        const int u = x + offsets[k][0], v = y + offsets[k][1];
        if (u < 0 || v < 0 || u >= W || v >= H) continue;
        const int t = seg[static_cast<std::size_t>(v) * W + u];
        if (t == seg[i] || std::find(added, added + n_added, t) != added + n_added) continue;
        added[n_added++] = t;
        samples[t].push_back(smp);
      }
    }

  PlaneFillStats stats;
  stats.segments = segments;
  std::vector<SegmentPlane> planes;
  std::vector<int> plane_of(N, -1);  // inliers: their plane
  std::vector<int> first_plane(segments, -1);
  for (int s = 0; s < segments; ++s) {
    const std::vector<Sample>& smp = samples[s];
    if (static_cast<int>(smp.size()) < o.min_inliers) continue;
    std::mt19937 rng(static_cast<std::uint32_t>(s) * 2654435761u + 1u);
    std::vector<int> left(smp.size());
    for (std::size_t i = 0; i < left.size(); ++i) left[i] = static_cast<int>(i);
    for (int k = 0; k < o.max_planes && static_cast<int>(left.size()) >= o.min_inliers; ++k) {
      SegmentPlane sp;
      const std::vector<int> in = Ransac(smp, left, o, rng, &sp.plane);
      if (static_cast<int>(in.size()) < std::max<double>(o.min_inliers, o.min_share * static_cast<double>(left.size())))
        break;
      sp.inv_min = sp.inv_max = smp[in[0]].inv;
      for (int i : in) {
        const std::size_t p = static_cast<std::size_t>(smp[i].y) * W + smp[i].x;
        if (seg[p] == s) plane_of[p] = static_cast<int>(planes.size());  // rim samples belong to another segment
        sp.inv_min = std::min(sp.inv_min, smp[i].inv), sp.inv_max = std::max(sp.inv_max, smp[i].inv);
        sp.confidence += conf[p];
      }
      sp.confidence /= static_cast<double>(in.size());
      planes.push_back(sp);
      if (plane_support) plane_support->push_back(SupportSample(smp, in, seg, W, s, support_samples));
      if (k == 0) ++stats.planar_segments, first_plane[s] = static_cast<int>(planes.size()) - 1;
      std::vector<int> rest;
      std::set_difference(left.begin(), left.end(), in.begin(), in.end(), std::back_inserter(rest));
      left = std::move(rest);
    }
  }
  stats.planes = static_cast<long long>(planes.size());

  // Flood each planar segment from its inliers (raster order: deterministic).
  std::vector<int> assigned = plane_of;
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < N; ++i)
    if (plane_of[i] >= 0) queue.push_back(i);
  while (!queue.empty()) {
    const std::size_t i = queue.front();
    queue.pop_front();
    const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
    const std::size_t next[4] = {i - 1, i + 1, i - W, i + W};
    const bool inside[4] = {x > 0, x + 1 < W, y > 0, y + 1 < H};
    for (int k = 0; k < 4; ++k)
      if (inside[k] && assigned[next[k]] < 0 && seg[next[k]] == seg[i]) {
        assigned[next[k]] = assigned[i];
        queue.push_back(next[k]);
      }
  }

  for (std::size_t i = 0; i < N; ++i) {
    if (assigned[i] < 0) assigned[i] = first_plane[seg[i]];  // a segment without inliers of its own
    if (assigned[i] < 0) continue;
    if (!o.fill_holes && !(d[i] > 0)) continue;
    const bool confirmed = d[i] > 0 && confirmations[i] >= o.min_confirmations;
    const bool inlier = plane_of[i] >= 0;
    if (confirmed && !inlier && o.keep_off_plane) continue;
    const SegmentPlane& sp = planes[static_cast<std::size_t>(assigned[i])];
    const double inv = sp.plane.At(static_cast<double>(i % W), static_cast<double>(i / W));
    if (!(inv >= 0.5 * sp.inv_min && inv <= 2 * sp.inv_max)) continue;
    d[i] = static_cast<float>(1.0 / inv);
    if (inlier) {
      ++stats.snapped;
      continue;
    }
    conf[i] = static_cast<float>(o.fill_confidence * sp.confidence);
    ++(confirmed ? stats.overridden : stats.filled);
    if (filled) (*filled)[i] = 1;
  }
  return stats;
}

}  // namespace v2m::dense
