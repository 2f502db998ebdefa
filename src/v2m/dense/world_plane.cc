#include "v2m/dense/world_plane.h"

#include "v2m/core/error.h"
#include "v2m/core/projection.h"

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

namespace v2m::dense {

void WorldPlaneOptions::Check() const {
  if (!(max_angle_deg > 0 && max_angle_deg < 90)) throw InvalidArgument("world planes: max_angle_deg must be in (0, 90)");
  if (!(tolerance > 0 && tolerance < 1)) throw InvalidArgument("world planes: tolerance must be in (0, 1)");
  if (min_frames < 1) throw InvalidArgument("world planes: min_frames must be ≥ 1");
  if (!(assign_tolerance > 0 && assign_tolerance < 1))
    throw InvalidArgument("world planes: assign_tolerance must be in (0, 1)");
  if (!(min_share > 0 && min_share <= 1)) throw InvalidArgument("world planes: min_share must be in (0, 1]");
  if (min_pixels < 1) throw InvalidArgument("world planes: min_pixels must be ≥ 1");
  if (!(candidate_share > 0 && candidate_share <= min_share))
    throw InvalidArgument("world planes: candidate_share must be in (0, min_share]");
  if (!(flat_contrast >= 0)) throw InvalidArgument("world planes: flat_contrast must be ≥ 0 (0: change nothing)");
  if (contrast_window < 1 || contrast_window % 2 == 0)
    throw InvalidArgument("world planes: contrast_window must be an odd number ≥ 1");
  if (support_samples < 3) throw InvalidArgument("world planes: support_samples must be ≥ 3");
}

namespace {

// First and second moments of a point set: its least-squares plane in
// orthogonal distances is through the centroid, normal to the direction of
// least scatter.
struct Moments {
  double n = 0;
  Vec3d sum = Vec3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  void Add(const Vec3d& X) { n += 1, sum += X, outer += X * X.transpose(); }
  // false: fewer than 3 points or no unique plane (collinear).
  bool Fit(const Vec3d& towards, WorldPlane* plane) const {
    if (n < 3) return false;
    const Vec3d mean = sum / n;
    const Eigen::Matrix3d scatter = outer / n - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    if (eig.info() != Eigen::Success || !(eig.eigenvalues()(1) > 1e-12 * std::max(1.0, eig.eigenvalues()(2))))
      return false;
    Vec3d normal = eig.eigenvectors().col(0).normalized();
    if (normal.dot(towards - mean) < 0) normal = -normal;
    plane->normal = normal, plane->offset = normal.dot(mean);
    return std::isfinite(plane->offset);
  }
};

double MedianAbsDistance(const WorldPlane& plane, const std::vector<Vec3d>& points) {
  std::vector<double> d(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) d[i] = std::abs(plane.SignedDistance(points[i]));
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

struct Cluster {
  Moments moments;
  WorldPlane plane;
  Vec3d camera;              // the first member's: orients the normal
  std::vector<int> members;  // hypothesis indices
};

// The cluster a hypothesis of plane `own` joins: normals within the angle,
// the smallest median distance within its tolerance; -1: none.
int BestCluster(const std::vector<Cluster>& clusters, const PlaneHypothesis& h, const WorldPlane& own,
                const WorldPlaneOptions& o) {
  const double cos_max = std::cos(o.max_angle_deg * M_PI / 180);
  int best = -1;
  double best_distance = o.tolerance * h.depth;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    if (clusters[c].plane.normal.dot(own.normal) < cos_max) continue;
    const double d = MedianAbsDistance(clusters[c].plane, h.points);
    if (d <= best_distance) best = static_cast<int>(c), best_distance = d;
  }
  return best;
}

// Depth along the optical axis where a pixel's ray meets a plane: with P
// normalised, the point of depth 1 is C + v(x, y), v affine in the pixel, so
// the plane's depth is (n·C − offset) / (−n·v) — positive only for a plane
// the camera sees from its front side.
struct PlaneDepth {
  double height = 0;       // n·C − offset (> 0: the camera is in front)
  double a = 0, b = 0, c = 0;  // −n·v(x, y) = a·x + b·y + c
  double At(int x, int y) const {
    const double denom = a * x + b * y + c;
    return denom > 0 ? height / denom : -1;
  }
};

PlaneDepth PlaneDepthIn(const ReferenceView& ref, const WorldPlane& p) {
  const Vec3d C = ref.center();
  const Vec3d v0 = ref.BackProject(Vec2d(0, 0), 1) - C;
  const Vec3d vx = ref.BackProject(Vec2d(1, 0), 1) - C - v0, vy = ref.BackProject(Vec2d(0, 1), 1) - C - v0;
  return {p.SignedDistance(C), -p.normal.dot(vx), -p.normal.dot(vy), -p.normal.dot(v0)};
}

// Standard deviation of the grey image over window × window pixels, in grey
// levels.
cv::Mat LocalContrast(const cv::Mat& image, int window) {
  cv::Mat grey, g, mean, mean_sq;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else grey = image;
  grey.convertTo(g, CV_32F);
  cv::blur(g, mean, cv::Size(window, window));
  cv::blur(g.mul(g), mean_sq, cv::Size(window, window));
  cv::Mat var = mean_sq - mean.mul(mean);
  cv::max(var, 0, var);
  cv::sqrt(var, var);
  return var;
}

bool Agrees(double d, double plane_depth, double tolerance) {
  return d > 0 && plane_depth > 0 && std::abs(d - plane_depth) <= tolerance * plane_depth;
}

// The planes that can agree with some depth of the map: seen from the front
// somewhere in the image, at depths that meet the map's range. 1/depth is
// affine in the pixel, so over the image it is extreme at the corners; a
// plane whose denominator changes sign in the image is kept. Skipping the
// others changes nothing (Agrees needs plane depths within the tolerance of
// a depth) and spares most of the per-pixel tests on a flight, where each
// frame sees a few of the scene's planes.
std::vector<int> PlanesInRange(const std::vector<PlaneDepth>& pd, const DepthMap& depth, double tolerance) {
  float d_min = std::numeric_limits<float>::infinity(), d_max = 0;
  for (float d : depth.depth())
    if (d > 0) d_min = std::min(d_min, d), d_max = std::max(d_max, d);
  std::vector<int> active;
  if (!(d_max > 0)) return active;
  const double lo = d_min / (1 + tolerance) * (1 - 1e-9),
               hi = tolerance < 1 ? d_max / (1 - tolerance) * (1 + 1e-9) : std::numeric_limits<double>::infinity();
  const double w = depth.width() - 1, h = depth.height() - 1;
  for (std::size_t p = 0; p < pd.size(); ++p) {
    const PlaneDepth& q = pd[p];
    if (!(q.height > 0)) continue;  // behind the plane: no depth is positive
    double den_min = std::numeric_limits<double>::infinity(), den_max = -den_min;
    for (const double x : {0.0, w})
      for (const double y : {0.0, h}) {
        const double den = q.a * x + q.b * y + q.c;
        den_min = std::min(den_min, den), den_max = std::max(den_max, den);
      }
    if (!(den_max > 0)) continue;  // seen from behind everywhere
    if (den_min > 0 && (q.height / den_max > hi || q.height / den_min < lo)) continue;
    active.push_back(static_cast<int>(p));
  }
  return active;
}

// Per segment, its candidate planes: front-facing ones that at least
// candidate_share of its depths agree with, when the best of them explains
// min_share (else none).
std::vector<std::vector<int>> ChoosePlanes(const int* seg, int segments, const DepthMap& depth,
                                           const std::vector<PlaneDepth>& pd, const WorldPlaneOptions& o) {
  const int W = depth.width(), H = depth.height(), n = static_cast<int>(pd.size());
  std::vector<long long> agree(static_cast<std::size_t>(segments) * n, 0), with_depth(segments, 0);
  const std::vector<int> active = PlanesInRange(pd, depth, o.assign_tolerance);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      const double d = depth.depth()[i];
      if (!(d > 0)) continue;
      ++with_depth[seg[i]];
      for (int p : active)
        if (Agrees(d, pd[p].At(x, y), o.assign_tolerance)) ++agree[static_cast<std::size_t>(seg[i]) * n + p];
    }
  std::vector<std::vector<int>> candidates(segments);
  for (int s = 0; s < segments; ++s) {
    const long long* a = &agree[static_cast<std::size_t>(s) * n];
    const double share = static_cast<double>(with_depth[s]);
    if (n == 0 || *std::max_element(a, a + n) < std::max<double>(o.min_pixels, o.min_share * share)) continue;
    for (int p = 0; p < n; ++p)
      if (a[p] >= std::max<double>(o.min_pixels, o.candidate_share * share)) candidates[s].push_back(p);
  }
  return candidates;
}

// Per pixel, distance (px) to the nearest pixel of its segment whose depth
// agrees with each plane that is a candidate somewhere in the frame (an
// empty Mat for the others).
std::vector<cv::Mat> SupportDistances(const int* seg, const std::vector<std::vector<int>>& candidates,
                                      const DepthMap& depth, const std::vector<PlaneDepth>& pd, double tolerance) {
  const int W = depth.width(), H = depth.height();
  std::vector<cv::Mat> dist(pd.size()), not_support(pd.size());
  for (const std::vector<int>& c : candidates)  // a scene of many planes has few per frame
    for (int p : c)
      if (not_support[static_cast<std::size_t>(p)].empty())
        not_support[static_cast<std::size_t>(p)] = cv::Mat(H, W, CV_8U, cv::Scalar(1));
  // One pass over the pixels, each tested against its own segment's
  // candidates only (a pass per plane cost most of the stage on the demo).
  std::vector<bool> any(pd.size(), false);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      for (int p : candidates[seg[i]])
        if (Agrees(depth.depth()[i], pd[static_cast<std::size_t>(p)].At(x, y), tolerance))
          not_support[static_cast<std::size_t>(p)].at<std::uint8_t>(y, x) = 0, any[static_cast<std::size_t>(p)] = true;
    }
  for (std::size_t p = 0; p < pd.size(); ++p)
    if (any[p]) cv::distanceTransform(not_support[p], dist[p], cv::DIST_L2, cv::DIST_MASK_PRECISE);
  return dist;
}

// The candidate whose support in the segment is nearest to the pixel, and its
// depth there (-1: none in front). Local, because the planes are unbounded:
// a table top's plane passes over the whole floor, the back wall's continues
// behind the side wall beyond a corner that one plain segment spans.
double NearestSupported(const std::vector<int>& candidates, const std::vector<cv::Mat>& dist,
                        const std::vector<PlaneDepth>& pd, int x, int y) {
  int best = -1;
  float nearest = 0;
  for (int p : candidates) {
    const cv::Mat& d = dist[static_cast<std::size_t>(p)];
    if (d.empty()) continue;
    const float r = d.at<float>(y, x);
    if (best < 0 || r < nearest) best = p, nearest = r;
  }
  return best < 0 ? -1 : pd[static_cast<std::size_t>(best)].At(x, y);
}

// The depths of each segment that agree with their pixel's plane: their
// range (a plane is not extrapolated beyond [0.5, 2] × it) and mean
// confidence.
struct SegmentSupport {
  double d_min = 0, d_max = 0, confidence = 0;
  long long n = 0;
};

std::vector<SegmentSupport> Supports(const int* seg, const std::vector<std::vector<int>>& candidates,
                                     const std::vector<double>& plane_depth, const DepthMap& depth, double tolerance) {
  std::vector<SegmentSupport> sup(candidates.size());
  for (std::size_t i = 0; i < plane_depth.size(); ++i) {
    const double d = depth.depth()[i];
    if (candidates[seg[i]].empty() || !Agrees(d, plane_depth[i], tolerance)) continue;
    SegmentSupport& s = sup[seg[i]];
    s.d_min = s.n ? std::min(s.d_min, d) : d, s.d_max = s.n ? std::max(s.d_max, d) : d;
    s.confidence += depth.confidence()[i], ++s.n;
  }
  for (SegmentSupport& s : sup)
    if (s.n) s.confidence /= static_cast<double>(s.n);
  return sup;
}

// Per pixel of a segment with candidates, the depth of its nearest supported
// candidate (NearestSupported; -1 elsewhere): computed once, read by the
// segments' support and by the fill.
std::vector<double> NearestPlaneDepths(const int* seg, const std::vector<std::vector<int>>& candidates,
                                       const std::vector<cv::Mat>& dist, const std::vector<PlaneDepth>& pd, int W,
                                       int H) {
  std::vector<double> plane_depth(static_cast<std::size_t>(W) * H, -1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      if (!candidates[seg[i]].empty()) plane_depth[i] = NearestSupported(candidates[seg[i]], dist, pd, x, y);
    }
  return plane_depth;
}

}  // namespace

PlaneHypothesis HypothesisFromSupport(int frame, const Mat34d& P, const std::vector<PixelDepth>& support) {
  const ReferenceView ref(P);
  PlaneHypothesis h;
  h.frame = frame;
  h.camera = ref.center();
  if (support.size() < 3) return h;
  std::vector<double> depths;
  for (const PixelDepth& s : support) {
    h.points.push_back(ref.BackProject(Vec2d(s.x, s.y), s.depth));
    depths.push_back(s.depth);
  }
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2), depths.end());
  h.depth = depths[depths.size() / 2];
  return h;
}

std::vector<WorldPlane> ClusterWorldPlanes(const std::vector<PlaneHypothesis>& hyp, const WorldPlaneOptions& o) {
  o.Check();
  std::vector<int> order(hyp.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return hyp[a].points.size() > hyp[b].points.size(); });
  std::vector<Cluster> clusters;
  for (int k : order) {
    const PlaneHypothesis& h = hyp[static_cast<std::size_t>(k)];
    Moments own;
    for (const Vec3d& X : h.points) own.Add(X);
    WorldPlane plane;
    if (!own.Fit(h.camera, &plane)) continue;
    const int c = BestCluster(clusters, h, plane, o);
    if (c < 0) {
      clusters.push_back({own, plane, h.camera, {k}});
      continue;
    }
    Cluster& cl = clusters[static_cast<std::size_t>(c)];
    for (const Vec3d& X : h.points) cl.moments.Add(X);
    cl.members.push_back(k);
    cl.moments.Fit(cl.camera, &cl.plane);
  }
  std::vector<WorldPlane> out;
  for (Cluster& cl : clusters) {
    // Refit on the members' points within their tolerance of the plane.
    Moments inliers;
    std::set<int> frames;
    for (int k : cl.members) {
      const PlaneHypothesis& h = hyp[static_cast<std::size_t>(k)];
      frames.insert(h.frame);
      for (const Vec3d& X : h.points)
        if (std::abs(cl.plane.SignedDistance(X)) <= o.tolerance * h.depth) inliers.Add(X);
    }
    WorldPlane p = cl.plane;
    if (!inliers.Fit(cl.camera, &p)) continue;
    p.frames = static_cast<int>(frames.size());
    p.points = static_cast<long long>(inliers.n);
    if (p.frames >= o.min_frames) out.push_back(p);
  }
  std::stable_sort(out.begin(), out.end(), [](const WorldPlane& a, const WorldPlane& b) { return a.points > b.points; });
  return out;
}

WorldFillStats ApplyWorldPlanes(const cv::Mat& image, const Mat34d& P, const std::vector<WorldPlane>& planes,
                                DepthMap& depth, const WorldPlaneOptions& o, const PlaneFillOptions& segmentation,
                                std::vector<std::uint8_t>* on_plane) {
  o.Check();
  segmentation.Check();
  const int W = depth.width(), H = depth.height();
  if (image.cols != W || image.rows != H || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw InvalidArgument("world planes: the image must be 8-bit grey or BGR of the depth map's size " +
                          SizeText(W, H));
  if (on_plane && on_plane->size() != static_cast<std::size_t>(W) * H)
    throw InvalidArgument("world planes: the on-plane mask must have one entry per pixel");
  const cv::Mat labels = SegmentImage(image, segmentation);
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  const int segments = static_cast<int>(max_label) + 1;
  const int* seg = labels.ptr<int>();
  const ReferenceView ref(P);
  std::vector<PlaneDepth> pd;
  for (const WorldPlane& p : planes) pd.push_back(PlaneDepthIn(ref, p));
  const std::vector<std::vector<int>> candidates = ChoosePlanes(seg, segments, depth, pd, o);
  const std::vector<cv::Mat> dist = SupportDistances(seg, candidates, depth, pd, o.assign_tolerance);
  const std::vector<double> plane_depth = NearestPlaneDepths(seg, candidates, dist, pd, W, H);
  const std::vector<SegmentSupport> sup = Supports(seg, candidates, plane_depth, depth, o.assign_tolerance);
  const cv::Mat contrast = LocalContrast(image, o.contrast_window);

  WorldFillStats stats;
  stats.segments = segments;
  stats.assigned_segments =
      std::count_if(candidates.begin(), candidates.end(), [](const std::vector<int>& c) { return !c.empty(); });
  std::vector<float>& d = depth.depth();
  std::vector<float>& conf = depth.confidence();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      // Only where the image is flat: elsewhere the matching had texture
      // and its depth (on the plane or in front of it) stands.
      if (candidates[seg[i]].empty() || !(contrast.at<float>(y, x) < o.flat_contrast)) continue;
      const SegmentSupport& s = sup[seg[i]];
      const double dp = plane_depth[i];
      if (!(dp >= 0.5 * s.d_min && dp <= 2 * s.d_max)) continue;
      if (Agrees(d[i], dp, o.assign_tolerance)) {
        d[i] = static_cast<float>(dp), ++stats.snapped;
        if (on_plane) (*on_plane)[i] = 1;
        continue;
      }
      if (!(d[i] > 0) && !segmentation.fill_holes) continue;
      d[i] = static_cast<float>(dp);
      conf[i] = static_cast<float>(segmentation.fill_confidence * s.confidence);
      ++stats.replaced;
      if (on_plane) (*on_plane)[i] = 1;
    }
  return stats;
}

}  // namespace v2m::dense
