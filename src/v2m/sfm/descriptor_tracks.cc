#include "v2m/sfm/descriptor_tracks.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/sfm/bearing_vectors.h"

#include <fmt/format.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

namespace v2m::sfm {

namespace {

Rgb8 ColourAt(const cv::Mat& image, const cv::Point2f& p) {
  const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, image.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, image.rows - 1);
  if (image.channels() == 1) {
    const std::uint8_t g = image.at<std::uint8_t>(y, x);
    return Rgb8(g, g, g);
  }
  const auto& bgr = image.at<cv::Vec3b>(y, x);
  return Rgb8(bgr[2], bgr[1], bgr[0]);
}

// RootSIFT: each descriptor L1-normalised and square-rooted, so that L2
// distances between them compare like the Hellinger kernel.
void ToRootSift(cv::Mat& descriptors) {
  for (int r = 0; r < descriptors.rows; ++r) {
    float* d = descriptors.ptr<float>(r);
    float sum = 0;
    for (int c = 0; c < descriptors.cols; ++c) sum += std::abs(d[c]);
    for (int c = 0; c < descriptors.cols; ++c) d[c] = sum > 0 ? std::sqrt(std::abs(d[c]) / sum) : 0.f;
  }
}

// For each row of `from`, the index of its nearest neighbour in `to` when it
// passes the ratio test, else −1.
std::vector<int> RatioMatches(const cv::Mat& from, const cv::Mat& to, double ratio) {
  std::vector<int> best(static_cast<std::size_t>(from.rows), -1);
  if (from.empty() || to.rows < 2) return best;
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(from, to, knn, 2);
  for (const auto& m : knn)
    if (m.size() == 2 && m[0].distance < ratio * m[1].distance) best[static_cast<std::size_t>(m[0].queryIdx)] = m[0].trainIdx;
  return best;
}

PairMatches MatchPair(const std::vector<ImageFeatures>& features, int i, int j, const Intrinsics& camera,
                      const DescriptorTrackOptions& options) {
  PairMatches out;
  out.image1 = i, out.image2 = j;
  const std::vector<int> ab = RatioMatches(features[i].descriptors, features[j].descriptors, options.ratio);
  const std::vector<int> ba = RatioMatches(features[j].descriptors, features[i].descriptors, options.ratio);
  std::vector<std::pair<int, int>> mutual;
  for (std::size_t a = 0; a < ab.size(); ++a)
    if (ab[a] >= 0 && ba[static_cast<std::size_t>(ab[a])] == static_cast<int>(a)) mutual.emplace_back(static_cast<int>(a), ab[a]);
  out.putative = static_cast<int>(mutual.size());
  std::vector<Vec3d> b1, b2;
  for (const auto& [a, b] : mutual) {
    b1.push_back(PixelToBearing(camera, features[i].pixels[a]));
    b2.push_back(PixelToBearing(camera, features[j].pixels[b]));
  }
  RelativePoseOptions verification = options.verification;
  verification.ransac.noise_angle_rad = PixelNoiseToAngle(camera, options.noise_px);
  verification.ransac.seed = options.seed ^ (static_cast<std::uint64_t>(i) << 32) ^ static_cast<std::uint64_t>(j);
  const RelativePose pose = EstimateRelativePose(b1, b2, verification);
  // A pure rotation or a short baseline still has correct inliers; only the
  // pose is of no use, which the local reconstruction finds out by itself.
  const bool usable = pose.ok() || pose.status == RelativePoseStatus::kPureRotation ||
                      pose.status == RelativePoseStatus::kSmallBaseline;
  out.status = usable ? "ok" : std::string(ToString(pose.status)) + ": " + pose.message;
  if (usable)
    for (int k : pose.inliers) out.inliers.push_back(mutual[static_cast<std::size_t>(k)]);
  return out;
}

// Union-find over the features of all images, by a flat index.
class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::size_t{0}); }
  std::size_t Find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // The smaller root becomes the parent, so the roots do not depend on the order of the unions.
  void Unite(std::size_t a, std::size_t b) {
    a = Find(a), b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

void CheckSize(const ImageFeatures& f, std::size_t image) {
  if (f.pixels.size() != f.colors.size() || static_cast<int>(f.pixels.size()) != f.descriptors.rows)
    throw InvalidArgument(fmt::format("descriptor tracks: image {} has {} features, {} colours and {} descriptors",
                                      image, f.pixels.size(), f.colors.size(), f.descriptors.rows));
}

}  // namespace

void DescriptorTrackOptions::Check() const {
  if (max_features < 8) throw InvalidArgument(fmt::format("descriptor tracks: max_features {}: expected >= 8", max_features));
  if (exhaustive_up_to < 0)
    throw InvalidArgument(fmt::format("descriptor tracks: exhaustive_up_to {}: expected >= 0", exhaustive_up_to));
  if (neighbours < 1) throw InvalidArgument(fmt::format("descriptor tracks: neighbours {}: expected >= 1", neighbours));
  if (!(contrast_threshold > 0))
    throw InvalidArgument(fmt::format("descriptor tracks: contrast_threshold {}: expected > 0", contrast_threshold));
  if (!(ratio > 0 && ratio <= 1)) throw InvalidArgument(fmt::format("descriptor tracks: ratio {}: expected in (0, 1]", ratio));
  if (!(noise_px > 0) || !std::isfinite(noise_px))
    throw InvalidArgument(fmt::format("descriptor tracks: noise_px {}: expected a finite value > 0", noise_px));
  verification.Check();
}

std::vector<std::pair<int, int>> MatchingPairs(int frames, int neighbours, bool loop) {
  std::set<std::pair<int, int>> pairs;
  for (int i = 0; i < frames; ++i)
    for (int k = 1; k <= neighbours; ++k) {
      const int j = i + k;
      if (j < frames) pairs.emplace(i, j);
      else if (loop && j % frames != i) pairs.emplace(std::min(i, j % frames), std::max(i, j % frames));
    }
  return {pairs.begin(), pairs.end()};
}

ImageFeatures ExtractFeatures(const cv::Mat& image, const std::string& name, const DescriptorTrackOptions& options) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw InvalidArgument(fmt::format("descriptor tracks: {}: expected an 8-bit grey or BGR image", name));
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features, 3, options.contrast_threshold);
  std::vector<cv::KeyPoint> keypoints;
  ImageFeatures f;
  sift->detectAndCompute(grey, cv::noArray(), keypoints, f.descriptors);
  ToRootSift(f.descriptors);
  for (const cv::KeyPoint& k : keypoints) {
    // OpenCV's keypoints have pixel centres at integer coordinates, as here.
    f.pixels.emplace_back(k.pt.x, k.pt.y);
    f.colors.push_back(ColourAt(image, k.pt));
  }
  return f;
}

std::vector<int> ChainOrder(int images, const std::vector<PairMatches>& pairs) {
  std::vector<const PairMatches*> edges;
  for (const PairMatches& p : pairs)
    if (!p.inliers.empty()) edges.push_back(&p);
  std::stable_sort(edges.begin(), edges.end(),
                   [](const PairMatches* a, const PairMatches* b) { return a->inliers.size() > b->inliers.size(); });
  std::vector<std::vector<int>> next(static_cast<std::size_t>(images));
  UnionFind chains(static_cast<std::size_t>(images));
  for (const PairMatches* e : edges) {
    const auto a = static_cast<std::size_t>(e->image1), b = static_cast<std::size_t>(e->image2);
    if (next[a].size() >= 2 || next[b].size() >= 2 || chains.Find(a) == chains.Find(b)) continue;
    chains.Unite(a, b);
    next[a].push_back(e->image2), next[b].push_back(e->image1);
  }
  // Walk each chain from its lower-numbered end; chains by their first image.
  std::vector<int> order;
  std::vector<bool> placed(static_cast<std::size_t>(images), false);
  for (int start = 0; start < images; ++start) {
    if (placed[start] || next[start].size() == 2) continue;
    for (int at = start, from = -1; at >= 0;) {
      order.push_back(at);
      placed[at] = true;
      int to = -1;
      for (int n : next[at])
        if (n != from) to = n;
      from = at, at = to;
    }
  }
  return order;
}

TrackSet TracksFromMatches(const std::vector<ImageFeatures>& features, const std::vector<PairMatches>& matches,
                           int* inconsistent) {
  std::vector<std::size_t> offset(features.size() + 1, 0);
  for (std::size_t i = 0; i < features.size(); ++i) {
    CheckSize(features[i], i);
    offset[i + 1] = offset[i] + features[i].pixels.size();
  }
  UnionFind sets(offset.back());
  for (const PairMatches& m : matches)
    for (const auto& [a, b] : m.inliers)
      sets.Unite(offset[static_cast<std::size_t>(m.image1)] + static_cast<std::size_t>(a),
                 offset[static_cast<std::size_t>(m.image2)] + static_cast<std::size_t>(b));
  // Components in order of their root (the lowest flat index): tracks in
  // order of first appearance.
  std::map<std::size_t, std::vector<Observation>> components;
  std::map<std::size_t, Rgb8> colour;
  for (std::size_t i = 0; i < features.size(); ++i)
    for (std::size_t k = 0; k < features[i].pixels.size(); ++k) {
      const std::size_t root = sets.Find(offset[i] + k);
      if (root == offset[i] + k) colour[root] = features[i].colors[k];  // the root is the first feature
      components[root].push_back({static_cast<int>(i), features[i].pixels[k]});
    }
  TrackSet out;
  int dropped = 0;
  for (auto& [root, observations] : components) {
    if (observations.size() < 2) continue;
    bool twice = false;
    for (std::size_t k = 1; k < observations.size(); ++k) twice |= observations[k].frame == observations[k - 1].frame;
    if (twice) {
      ++dropped;
      continue;
    }
    Track t;
    t.observations = std::move(observations);  // already sorted by image
    t.color = colour[root];
    out.tracks.push_back(std::move(t));
  }
  if (inconsistent) *inconsistent = dropped;
  return out;
}

std::vector<FrameTrackStats> TrackStatsOf(const TrackSet& tracks) {
  std::vector<FrameTrackStats> stats(tracks.frame_names.size());
  for (std::size_t f = 0; f < stats.size(); ++f) stats[f].name = tracks.frame_names[f];
  for (const Track& t : tracks.tracks) {
    const auto& o = t.observations;
    for (std::size_t k = 0; k < o.size(); ++k) {
      FrameTrackStats& s = stats.at(static_cast<std::size_t>(o[k].frame));
      ++s.alive;
      if (k == 0) ++s.created;
      else if (o[k - 1].frame == o[k].frame - 1) ++s.tracked;
      else ++s.reacquired;
      const bool next_is_following = k + 1 < o.size() && o[k + 1].frame == o[k].frame + 1;
      if (!next_is_following && o[k].frame + 1 < static_cast<int>(stats.size())) ++stats[o[k].frame + 1].lost;
    }
  }
  return stats;
}

// The tracks of the matches with the images renumbered: frame k is image order[k].
TrackSet TracksInOrder(const std::vector<ImageFeatures>& features, const std::vector<std::string>& names,
                       const std::vector<PairMatches>& pairs, const std::vector<int>& order, int* inconsistent) {
  std::vector<int> position(order.size());
  std::vector<ImageFeatures> ordered;
  std::vector<std::string> ordered_names;
  for (std::size_t k = 0; k < order.size(); ++k) {
    position[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
    ordered.push_back(features[static_cast<std::size_t>(order[k])]);
    ordered_names.push_back(names[static_cast<std::size_t>(order[k])]);
  }
  std::vector<PairMatches> renumbered = pairs;
  for (PairMatches& m : renumbered) {
    m.image1 = position[m.image1], m.image2 = position[m.image2];
    if (m.image1 > m.image2) {
      std::swap(m.image1, m.image2);
      for (auto& [a, b] : m.inliers) std::swap(a, b);
    }
  }
  TrackSet tracks = TracksFromMatches(ordered, renumbered, inconsistent);
  tracks.frame_names = std::move(ordered_names);
  return tracks;
}

DescriptorTrackResult BuildDescriptorTracks(const std::vector<ImageFeatures>& features,
                                            const std::vector<std::string>& names, const Intrinsics& initial,
                                            const DescriptorTrackOptions& options) {
  options.Check();
  if (features.size() < 2 || names.size() != features.size())
    throw InvalidArgument(fmt::format("descriptor tracks: {} feature sets and {} names: expected at least 2 of each, "
                                      "as many names as sets", features.size(), names.size()));
  initial.Validate("descriptor tracks camera");
  const int n = static_cast<int>(features.size());
  const bool exhaustive = n <= options.exhaustive_up_to;
  const std::vector<std::pair<int, int>> pairs = MatchingPairs(n, exhaustive ? n : options.neighbours, options.loop);
  DescriptorTrackResult out;
  out.pairs.resize(pairs.size());
  ParallelFor(0, static_cast<std::int64_t>(pairs.size()), [&](std::int64_t p0, std::int64_t p1) {
    for (std::int64_t p = p0; p < p1; ++p)
      out.pairs[p] = MatchPair(features, pairs[p].first, pairs[p].second, initial, options);
  });
  out.order.resize(static_cast<std::size_t>(n));
  std::iota(out.order.begin(), out.order.end(), 0);
  if (exhaustive) out.order = ChainOrder(n, out.pairs);
  out.tracks = TracksInOrder(features, names, out.pairs, out.order, &out.inconsistent_tracks);
  out.tracks.width = initial.width;
  out.tracks.height = initial.height;
  out.stats = TrackStatsOf(out.tracks);
  for (const ImageFeatures& f : features) out.features += static_cast<int>(f.pixels.size());
  return out;
}

}  // namespace v2m::sfm
